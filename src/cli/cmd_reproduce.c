/* `impactdem reproduce`: placeholder, filled in below. */
#include <stdio.h>

#include "cli.h"

int cmd_reproduce(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    fprintf(stderr, "impactdem reproduce: error: not implemented yet\n");
    return 2;
}
