/* Vector table, reset and fault handlers for the QEMU MPS2 Cortex-M boards.
 *
 * Reset: enable the FPU (when compiled for one), copy .data, zero .bss, open
 * the semihosting stdio handles, call main and exit the emulator with main's
 * return value through semihosting SYS_EXIT_EXTENDED.  Every other exception
 * prints its name and the stacked registers, then exits TRACKSLIP_FAULT_EXIT.
 */
#include <stdio.h>
#include <string.h>

#include "trackslip_mcu.h"

#define SEMIHOST_SYS_OPEN 0x01
#define SEMIHOST_SYS_WRITE 0x05
#define SEMIHOST_SYS_EXIT_EXTENDED 0x20
#define ADP_STOPPED_APPLICATION_EXIT 0x20026u

#define SCB_CPACR (*(volatile uint32_t *)0xE000ED88u)
#define SCB_CFSR (*(volatile uint32_t *)0xE000ED28u)
#define SCB_HFSR (*(volatile uint32_t *)0xE000ED2Cu)
#define SCB_MMFAR (*(volatile uint32_t *)0xE000ED34u)
#define SCB_BFAR (*(volatile uint32_t *)0xE000ED38u)

#define N_VECTORS (16 + 64)

extern uint32_t _sidata[], _sdata[], _edata[], _sbss[], _ebss[], _estack[];
extern int main(void);
extern void initialise_monitor_handles(void);

void Reset_Handler(void) __attribute__((noreturn));
void Fault_Handler(void);

__attribute__((section(".isr_vector"), used))
static void (*const vector_table[N_VECTORS])(void) = {
    [0] = (void (*)(void))_estack,
    [1] = Reset_Handler,
    [2 ... N_VECTORS - 1] = Fault_Handler,
};

static int semihost(int op, const void *arg)
{
    register int r0 __asm("r0") = op;
    register const void *r1 __asm("r1") = arg;
    __asm volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}

/* Write to the host's stdout: ":tt" opened for writing (mode 4) is stdout,
 * where newlib's printf output goes too (SYS_WRITE0 would go to stderr). */
static void semihost_puts(const char *text)
{
    const uint32_t open_block[3] = {(uint32_t)":tt", 4, 3};
    const int handle = semihost(SEMIHOST_SYS_OPEN, open_block);
    const uint32_t write_block[3] = {(uint32_t)handle, (uint32_t)text, (uint32_t)strlen(text)};
    semihost(SEMIHOST_SYS_WRITE, write_block);
}

static __attribute__((noreturn)) void semihost_exit(int code)
{
    const uint32_t block[2] = {ADP_STOPPED_APPLICATION_EXIT, (uint32_t)code};
    semihost(SEMIHOST_SYS_EXIT_EXTENDED, block);
    for (;;) {
    }
}

void trackslip_exit(int code)
{
    fflush(stdout);
    fflush(stderr);
    semihost_exit(code);
}

void Reset_Handler(void)
{
#if defined(__ARM_FP)
    SCB_CPACR |= 0xFu << 20; /* CP10, CP11: full access */
    __asm volatile("dsb\n\tisb" ::: "memory");
#endif
    memcpy(_sdata, _sidata, (size_t)((char *)_edata - (char *)_sdata));
    memset(_sbss, 0, (size_t)((char *)_ebss - (char *)_sbss));
    initialise_monitor_handles();
    trackslip_exit(main());
}

static char *put_str(char *p, const char *s)
{
    while (*s) {
        *p++ = *s++;
    }
    return p;
}

static char *put_hex(char *p, const char *label, uint32_t v)
{
    p = put_str(p, label);
    p = put_str(p, "=0x");
    for (int shift = 28; shift >= 0; shift -= 4) {
        *p++ = "0123456789abcdef"[(v >> shift) & 0xFu];
    }
    return p;
}

static const char *exception_name(uint32_t ipsr)
{
    static const char *const names[] = {
        "Thread", "Reset", "NMI", "HardFault", "MemManage", "BusFault",
        "UsageFault", "Reserved", "Reserved", "Reserved", "Reserved",
        "SVCall", "DebugMonitor", "Reserved", "PendSV", "SysTick",
    };
    return ipsr < 16 ? names[ipsr] : "IRQ";
}

/* Called from Fault_Handler with the stacked exception frame. */
__attribute__((used, noreturn)) void trackslip_fault_report(const uint32_t *frame)
{
    static char msg[256];
    uint32_t ipsr;
    __asm volatile("mrs %0, ipsr" : "=r"(ipsr));
    ipsr &= 0x1FFu;
    char *p = put_str(msg, "trackslip: fault: ");
    p = put_str(p, exception_name(ipsr));
    p = put_hex(p, " ipsr", ipsr);
    p = put_hex(p, " pc", frame[6]);
    p = put_hex(p, " lr", frame[5]);
    p = put_hex(p, " cfsr", SCB_CFSR);
    p = put_hex(p, " hfsr", SCB_HFSR);
    p = put_hex(p, " mmfar", SCB_MMFAR);
    p = put_hex(p, " bfar", SCB_BFAR);
    p = put_str(p, "\n");
    *p = '\0';
    fflush(stdout);
    semihost_puts(msg);
    semihost_exit(TRACKSLIP_FAULT_EXIT);
}

/* Pass the active stack (MSP or PSP, from EXC_RETURN bit 2) to the report. */
__attribute__((naked)) void Fault_Handler(void)
{
    __asm volatile(
        "    tst   lr, #4\n"
        "    ite   eq\n"
        "    mrseq r0, msp\n"
        "    mrsne r0, psp\n"
        "    b     trackslip_fault_report\n");
}
