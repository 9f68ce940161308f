/* za_version.h - zalpha's version, the one place it is written.
 *
 * The programs print it (--version) and the Makefile reads it from this
 * line for zalpha.pc (mk/install.mk): keep the #define on one line. */
#ifndef ZA_VERSION_H
#define ZA_VERSION_H

#define ZA_VERSION "0.1.0"

#endif
