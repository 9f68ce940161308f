/* out_file.c - see out_file.h. */
#include <stdio.h>
#include <sys/stat.h>

#include "out_file.h"

int out_file_check(const char *prog, const char *path)
{
    struct stat st;
    if (stat(path, &st) != 0 || S_ISREG(st.st_mode))
        return 0; /* a missing target is created; any other error shows at the write */
    fprintf(stderr, "%s: %s: not a regular file (outputs are written to a temporary file and renamed over it)\n",
            prog, path);
    return -1;
}
