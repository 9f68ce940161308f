/* huge_pages.h - advise Linux to back the static buffers with huge pages. */
#ifndef HUGE_PAGES_H
#define HUGE_PAGES_H

/* Asks for transparent huge pages over the program's zero-initialised
 * data (.bss), where the core keeps every buffer.  Advice only: without
 * the kernel's support nothing changes and nothing is reported. */
void huge_pages_advise(void);

#endif
