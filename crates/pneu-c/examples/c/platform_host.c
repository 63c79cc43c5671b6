/* The host platform of demo.c: stdio. */
#include <stdio.h>

#include "platform.h"

void pneu_out(const char *s) { fputs(s, stdout); }
void pneu_out_hex(uint64_t x) { printf("%016llx", (unsigned long long)x); }
int main(void) { return pneu_demo(); }
