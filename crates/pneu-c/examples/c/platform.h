/* What demo.c needs from its platform: text output and an entry point. */
#ifndef PNEU_DEMO_PLATFORM_H
#define PNEU_DEMO_PLATFORM_H
#include <stdint.h>
void pneu_out(const char *s);
void pneu_out_hex(uint64_t x);
int pneu_demo(void);
#endif
