/* The Cortex-M platform of demo.c under QEMU: a vector table, a reset handler that sets up
 * .data/.bss and the FPU, and ARM semihosting for output and exit. No C library needed
 * beyond what libpneu.a provides (memcpy, memset). */
#include <stdint.h>

#include "platform.h"

extern uint32_t _sidata, _sdata, _edata, _sbss, _ebss, _estack;

static int semihost(int op, void *arg) {
    register int r0 __asm__("r0") = op;
    register void *r1 __asm__("r1") = arg;
    __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}

void pneu_out(const char *s) { semihost(0x04, (void *)s); /* SYS_WRITE0 */ }

void pneu_out_hex(uint64_t x) {
    char b[17];
    for (int i = 15; i >= 0; i--) {
        b[i] = "0123456789abcdef"[x & 0xf];
        x >>= 4;
    }
    b[16] = 0;
    pneu_out(b);
}

static void exit_qemu(int code) {
    /* SYS_EXIT: ADP_Stopped_ApplicationExit is exit status 0, RunTimeErrorUnknown status 1 */
    semihost(0x18, (void *)(uintptr_t)(code == 0 ? 0x20026u : 0x20024u));
    for (;;) {}
}

void reset_handler(void) {
    uint32_t *src = &_sidata, *dst = &_sdata;
    while (dst < &_edata) *dst++ = *src++;
    for (dst = &_sbss; dst < &_ebss;) *dst++ = 0;
    /* enable the FPU: CP10 and CP11 full access */
    *(volatile uint32_t *)0xE000ED88 |= 0xFu << 20;
    __asm__ volatile("dsb; isb");
    exit_qemu(pneu_demo());
}

static void fault_handler(void) {
    pneu_out("FAIL: hard fault\n");
    exit_qemu(2);
}

__attribute__((section(".vectors"), used)) static const void *vectors[16] = {
    &_estack, reset_handler, fault_handler, fault_handler, fault_handler, fault_handler, fault_handler,
};
