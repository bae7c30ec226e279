/* QEMU TCG plugin: count guest instructions executed between marker calls.
 *
 * Arguments (hex or decimal addresses, Thumb bit cleared):
 *   begin=A,begin_end=B   the begin marker function occupies [A, B)
 *   end=C,end_end=D       the end marker function occupies [C, D)
 *   out=PATH              one line per region is appended to PATH
 * Each time the begin marker is entered a region starts; when the end marker
 * is entered the number of instructions executed in between, outside the two
 * marker functions, is written.  That number includes the branch into the end
 * marker; trackslip_gen.mcu subtracts it.
 *
 * Debian ships no qemu-plugin.h, so the few API declarations used are given
 * here, as in QEMU 7.2 (QEMU_PLUGIN_VERSION 1).
 */
#include <inttypes.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#ifndef TRACKSLIP_PLUGIN_API_VERSION
#define TRACKSLIP_PLUGIN_API_VERSION 1
#endif

/* ---- subset of include/qemu/qemu-plugin.h (plugin API version 1) ---- */
#define QEMU_PLUGIN_EXPORT __attribute__((visibility("default")))
typedef uint64_t qemu_plugin_id_t;
typedef struct qemu_info_t qemu_info_t; /* only passed through */
struct qemu_plugin_tb;
struct qemu_plugin_insn;
enum qemu_plugin_cb_flags {
    QEMU_PLUGIN_CB_NO_REGS,
    QEMU_PLUGIN_CB_R_REGS,
    QEMU_PLUGIN_CB_RW_REGS,
};
enum qemu_plugin_op {
    QEMU_PLUGIN_INLINE_ADD_U64,
};
typedef void (*qemu_plugin_udata_cb_t)(qemu_plugin_id_t id, void *userdata);
typedef void (*qemu_plugin_vcpu_udata_cb_t)(unsigned int vcpu_index, void *userdata);
typedef void (*qemu_plugin_vcpu_tb_trans_cb_t)(qemu_plugin_id_t id, struct qemu_plugin_tb *tb);

void qemu_plugin_register_vcpu_tb_trans_cb(qemu_plugin_id_t id, qemu_plugin_vcpu_tb_trans_cb_t cb);
void qemu_plugin_register_vcpu_insn_exec_cb(struct qemu_plugin_insn *insn,
                                            qemu_plugin_vcpu_udata_cb_t cb,
                                            enum qemu_plugin_cb_flags flags, void *userdata);
void qemu_plugin_register_vcpu_insn_exec_inline(struct qemu_plugin_insn *insn,
                                                enum qemu_plugin_op op, void *ptr, uint64_t imm);
void qemu_plugin_register_atexit_cb(qemu_plugin_id_t id, qemu_plugin_udata_cb_t cb,
                                    void *userdata);
size_t qemu_plugin_tb_n_insns(const struct qemu_plugin_tb *tb);
struct qemu_plugin_insn *qemu_plugin_tb_get_insn(const struct qemu_plugin_tb *tb, size_t idx);
uint64_t qemu_plugin_insn_vaddr(const struct qemu_plugin_insn *insn);
/* ---- end of API subset ---- */

QEMU_PLUGIN_EXPORT int qemu_plugin_version = TRACKSLIP_PLUGIN_API_VERSION;

static uint64_t executed;   /* instructions outside the markers (inline add) */
static uint64_t region_start;
static bool in_region;
static uint64_t begin_lo, begin_hi, end_lo, end_hi;
static FILE *out;

static void on_begin(unsigned int vcpu_index, void *userdata)
{
    (void)vcpu_index;
    (void)userdata;
    region_start = executed;
    in_region = true;
}

static void on_end(unsigned int vcpu_index, void *userdata)
{
    (void)vcpu_index;
    (void)userdata;
    if (in_region) {
        fprintf(out, "%" PRIu64 "\n", executed - region_start);
        fflush(out);
        in_region = false;
    }
}

static void on_tb_trans(qemu_plugin_id_t id, struct qemu_plugin_tb *tb)
{
    (void)id;
    size_t n = qemu_plugin_tb_n_insns(tb);
    for (size_t i = 0; i < n; ++i) {
        struct qemu_plugin_insn *insn = qemu_plugin_tb_get_insn(tb, i);
        uint64_t pc = qemu_plugin_insn_vaddr(insn);
        if (pc == begin_lo) {
            qemu_plugin_register_vcpu_insn_exec_cb(insn, on_begin, QEMU_PLUGIN_CB_NO_REGS, NULL);
        } else if (pc == end_lo) {
            qemu_plugin_register_vcpu_insn_exec_cb(insn, on_end, QEMU_PLUGIN_CB_NO_REGS, NULL);
        }
        bool in_marker = (pc >= begin_lo && pc < begin_hi) || (pc >= end_lo && pc < end_hi);
        if (!in_marker) {
            qemu_plugin_register_vcpu_insn_exec_inline(insn, QEMU_PLUGIN_INLINE_ADD_U64,
                                                       &executed, 1);
        }
    }
}

static void on_atexit(qemu_plugin_id_t id, void *userdata)
{
    (void)id;
    (void)userdata;
    if (out) {
        fclose(out);
        out = NULL;
    }
}

static bool parse_arg(const char *arg, const char *key, const char **value)
{
    size_t len = strlen(key);
    if (strncmp(arg, key, len) == 0 && arg[len] == '=') {
        *value = arg + len + 1;
        return true;
    }
    return false;
}

static bool parse_addr(const char *text, uint64_t *addr)
{
    char *rest;
    *addr = strtoull(text, &rest, 0);
    return rest != text && *rest == '\0';
}

QEMU_PLUGIN_EXPORT int qemu_plugin_install(qemu_plugin_id_t id, const qemu_info_t *info,
                                           int argc, char **argv)
{
    (void)info;
    const char *path = NULL;
    const char *value;
    int seen = 0;
    for (int i = 0; i < argc; ++i) {
        bool ok = true;
        if (parse_arg(argv[i], "begin", &value)) {
            ok = parse_addr(value, &begin_lo), seen |= 1;
        } else if (parse_arg(argv[i], "begin_end", &value)) {
            ok = parse_addr(value, &begin_hi), seen |= 2;
        } else if (parse_arg(argv[i], "end", &value)) {
            ok = parse_addr(value, &end_lo), seen |= 4;
        } else if (parse_arg(argv[i], "end_end", &value)) {
            ok = parse_addr(value, &end_hi), seen |= 8;
        } else if (parse_arg(argv[i], "out", &value)) {
            path = value, seen |= 16;
        } else {
            ok = false;
        }
        if (!ok) {
            fprintf(stderr, "trackslip insn-count plugin: bad argument '%s'\n", argv[i]);
            return 1;
        }
    }
    if (seen != 31) {
        fprintf(stderr, "trackslip insn-count plugin: needs begin, begin_end, end, end_end, out\n");
        return 1;
    }
    out = fopen(path, "w");
    if (!out) {
        fprintf(stderr, "trackslip insn-count plugin: cannot open '%s'\n", path);
        return 1;
    }
    qemu_plugin_register_vcpu_tb_trans_cb(id, on_tb_trans);
    qemu_plugin_register_atexit_cb(id, on_atexit, NULL);
    return 0;
}
