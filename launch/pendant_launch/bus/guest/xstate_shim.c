/* LD_PRELOAD shim that lets Debian 12's linux.uml (6.1) run on hosts with a large XSAVE area
 * (AVX-512, AMX).
 *
 * Why: UML restores a guest's FPU state with PTRACE_SETREGSET(NT_X86_XSTATE) from a buffer sized
 * for the XSAVE layouts it knows. Current host kernels accept that request only when the buffer is
 * exactly the host's full user XSAVE size, and answer EFAULT otherwise; UML then dies with
 * "userspace - ptrace set fp regs failed, errno = 14" before init runs.
 *
 * What: for that one request with a short buffer, copy UML's bytes into a zeroed buffer of the host's
 * full XSAVE size (legacy area, header and the components UML knows), clear the header's bits for the
 * components beyond UML's buffer (restored to their init state) and write the full-size buffer.
 * Every other ptrace request goes straight to libc. Measured on an AMX host: UML's buffer is 2696
 * bytes (x87, SSE, AVX, AVX-512 opmask/ZMM), the host's 11008; only the AMX tile components fall
 * outside, and those need an explicit arch_prctl permission that nothing in the guest requests, so
 * resetting them loses no state.
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <elf.h>
#include <stdarg.h>
#include <stdint.h>
#include <string.h>
#include <sys/ptrace.h>
#include <sys/types.h>
#include <sys/uio.h>

#ifndef NT_X86_XSTATE
#define NT_X86_XSTATE 0x202
#endif

enum { kXsaveMax = 1 << 15, kHeaderOffset = 512, kHeaderSize = 64 };

typedef long (*ptrace_fn)(enum __ptrace_request, ...);

static _Alignas(64) unsigned char full_area[kXsaveMax];

long ptrace(enum __ptrace_request request, ...) {
  static ptrace_fn real_ptrace;
  va_list ap;
  va_start(ap, request);
  pid_t pid = va_arg(ap, pid_t);
  void* addr = va_arg(ap, void*);
  void* data = va_arg(ap, void*);
  va_end(ap);
  if (!real_ptrace) real_ptrace = (ptrace_fn)dlsym(RTLD_NEXT, "ptrace");

  if (request == PTRACE_SETREGSET && (uintptr_t)addr == NT_X86_XSTATE && data) {
    /* Learnt once (cpuid is a VM exit under a hypervisor, so never per call): the host's full
     * XSAVE size and which components lie inside UML's buffer. */
    static size_t full_size, uml_size;
    static uint64_t keep;
    struct iovec* uml_iov = (struct iovec*)data;
    if (full_size == 0) {
      struct iovec full = {full_area, sizeof full_area};
      if (real_ptrace(PTRACE_GETREGSET, pid, addr, &full) != 0) return real_ptrace(request, pid, addr, data);
      full_size = full.iov_len;
      uml_size = uml_iov->iov_len;
      keep = 3; /* x87 and SSE live in the legacy area */
      for (unsigned bit = 2; bit < 64; ++bit) {
        unsigned eax, ebx, ecx, edx;
        __asm__ volatile("cpuid" : "=a"(eax), "=b"(ebx), "=c"(ecx), "=d"(edx) : "a"(0xd), "c"(bit));
        /* eax: size, ebx: standard-format offset of component `bit` */
        if (eax != 0 && (size_t)ebx + eax <= uml_size) keep |= 1ull << bit;
      }
      memset(full_area, 0, sizeof full_area);
    }
    if (uml_iov->iov_len == uml_size && uml_size < full_size &&
        uml_size >= kHeaderOffset + kHeaderSize) {
      /* Bytes past uml_size stay zero; their components are marked as in init state. */
      memcpy(full_area, uml_iov->iov_base, uml_size);
      uint64_t xstate_bv;
      memcpy(&xstate_bv, full_area + kHeaderOffset, sizeof xstate_bv);
      xstate_bv &= keep;
      memcpy(full_area + kHeaderOffset, &xstate_bv, sizeof xstate_bv);
      struct iovec full = {full_area, full_size};
      return real_ptrace(PTRACE_SETREGSET, pid, addr, &full);
    }
  }
  return real_ptrace(request, pid, addr, data);
}
