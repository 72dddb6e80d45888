/* Write faults for the full-disk tests (tests/scenes/test_disk_and_limits.py), loaded with
 * LD_PRELOAD into wetcd. At the first write to a file whose path ends with
 * WETCD_WRITE_FAULT_FILE (say "checkpoint_00000008.h5.tmp"), WETCD_WRITE_FAULT decides:
 *   "fill PATH"  another process fills the disk: PATH is written until the file system is full,
 *                then the write goes on (it succeeds only where its room was held before);
 *   "eio"        the disk fails: this and every later write to that file return EIO.
 * Every write entry point that Open MPI's I/O (fbtl posix) and the C library use is wrapped. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <errno.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/syscall.h>
#include <sys/uio.h>
#include <unistd.h>

static int faulted_fd = -1; /* the file that met the fault (eio: fails from then on) */
static int fault_done = 0;

static int names_the_file(int fd) {
  const char* suffix = getenv("WETCD_WRITE_FAULT_FILE");
  if (suffix == NULL || *suffix == '\0') return 0;
  char link[64], path[4096];
  snprintf(link, sizeof link, "/proc/self/fd/%d", fd);
  const ssize_t n = readlink(link, path, sizeof path - 1);
  if (n < 0) return 0;
  path[n] = '\0';
  const size_t k = strlen(suffix);
  return (size_t)n >= k && strcmp(path + n - k, suffix) == 0;
}

static void fill_the_disk(const char* filler) {
  const int f = open(filler, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (f < 0) return;
  static char zeros[4096];
  /* raw syscalls: not through the wrappers below */
  while (syscall(SYS_write, f, zeros, sizeof zeros) > 0) {
  }
  while (syscall(SYS_write, f, zeros, 1) > 0) {
  }
  close(f);
}

/* 1: this write fails with EIO */
static int fault(int fd) {
  if (fault_done) return fd == faulted_fd;
  if (!names_the_file(fd)) return 0;
  fault_done = 1;
  faulted_fd = fd;
  const char* what = getenv("WETCD_WRITE_FAULT");
  if (what != NULL && strncmp(what, "fill ", 5) == 0) {
    faulted_fd = -1;
    fill_the_disk(what + 5);
    return 0;
  }
  return what != NULL && strcmp(what, "eio") == 0;
}

#define REAL(name)                                    \
  static __typeof__(name)* real = NULL;               \
  if (real == NULL) real = (__typeof__(name)*)dlsym(RTLD_NEXT, #name)
#define FAIL_IF_FAULTED(fd) \
  if (fault(fd)) {          \
    errno = EIO;            \
    return -1;              \
  }

ssize_t write(int fd, const void* data, size_t n) {
  REAL(write);
  FAIL_IF_FAULTED(fd);
  return real(fd, data, n);
}
ssize_t pwrite(int fd, const void* data, size_t n, off_t at) {
  REAL(pwrite);
  FAIL_IF_FAULTED(fd);
  return real(fd, data, n, at);
}
ssize_t pwrite64(int fd, const void* data, size_t n, off_t at) {
  REAL(pwrite64);
  FAIL_IF_FAULTED(fd);
  return real(fd, data, n, at);
}
ssize_t writev(int fd, const struct iovec* v, int count) {
  REAL(writev);
  FAIL_IF_FAULTED(fd);
  return real(fd, v, count);
}
ssize_t pwritev(int fd, const struct iovec* v, int count, off_t at) {
  REAL(pwritev);
  FAIL_IF_FAULTED(fd);
  return real(fd, v, count, at);
}
ssize_t pwritev64(int fd, const struct iovec* v, int count, off_t at) {
  REAL(pwritev64);
  FAIL_IF_FAULTED(fd);
  return real(fd, v, count, at);
}
