/* wire_cmd.h - `zalpha wire`: the testbed's wire-frame screen as an image. */
#ifndef ZX_WIRE_CMD_H
#define ZX_WIRE_CMD_H

/* argv[0] is "wire".  Returns the exit status (0, 1 error, 2 usage). */
int wire_main(int argc, char **argv);

#endif
