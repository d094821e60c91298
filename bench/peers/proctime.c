/* Times a whole process (issue 16: kanesim against a peer is timed as the
 * whole `kanesim run`, loading included):
 *   proctime CMD [ARGS...]
 * runs CMD and then prints to stderr
 *   proctime wall_s=... cpu_s=... user_s=... sys_s=... maxrss_kb=... status=...
 * wall: CLOCK_MONOTONIC from before fork to after wait4 (exec and dynamic
 * loading included); cpu: the child's user + system time from wait4.
 * Exits with CMD's status. No kanesim code. */
#define _POSIX_C_SOURCE 200809L
#define _DEFAULT_SOURCE
#include <stdio.h>
#include <stdlib.h>
#include <sys/resource.h>
#include <sys/time.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

static double mono(void) {
  struct timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int main(int argc, char **argv) {
  if (argc < 2) {
    fprintf(stderr, "usage: proctime CMD [ARGS...]\n");
    return 2;
  }
  double w0 = mono();
  pid_t pid = fork();
  if (pid < 0) {
    perror("proctime: fork");
    return 2;
  }
  if (pid == 0) {
    execvp(argv[1], argv + 1);
    perror("proctime: exec");
    _exit(127);
  }
  int st = 0;
  struct rusage ru;
  if (wait4(pid, &st, 0, &ru) < 0) {
    perror("proctime: wait4");
    return 2;
  }
  double wall = mono() - w0;
  double us = (double)ru.ru_utime.tv_sec + 1e-6 * (double)ru.ru_utime.tv_usec;
  double ss = (double)ru.ru_stime.tv_sec + 1e-6 * (double)ru.ru_stime.tv_usec;
  int code = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  fprintf(stderr, "proctime wall_s=%.6f cpu_s=%.6f user_s=%.6f sys_s=%.6f maxrss_kb=%ld status=%d\n", wall, us + ss, us,
          ss, ru.ru_maxrss, code);
  return code;
}
