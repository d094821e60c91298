/* Running the cases of a sweep through GNU parallel or a SLURM job array (sweep_launch.h). */
#define _POSIX_C_SOURCE 200809L /* setenv */
#include "sweep_launch.h"

#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "cli_opts.h"
#include "commands.h"
#include "sweep_case.h"
#include "sweep_io.h"

/* Count the results on disk (sweep_launch.h). */
void sw_count_results(const sw_spec *sp, long *ok, long *failed) {
  *ok = *failed = 0;
  for (long k = 0; k < sp->ncase; k++) {
    char d[PATH_MAX], p[PATH_MAX + 16], msg[64];
    if (sw_case_dir(sp, k, d, sizeof d) || sw_path(p, sizeof p, "%s/result.json", d)) continue;
    json_t *r = sw_read_json(p, msg, sizeof msg);
    if (!r) continue;
    const char *s = json_string_value(json_object_get(r, "status"));
    if (s && !strcmp(s, "ok")) (*ok)++;
    else (*failed)++;
    json_decref(r);
  }
}

/* Run the cases through GNU parallel (sweep_launch.h). */
int sw_launch_parallel(const sw_spec *sp, long jobs, int resume) {
  char exe[PATH_MAX], joblog[PATH_MAX], list[PATH_MAX], casearg[PATH_MAX], home[PATH_MAX], jtext[32];
  if (sw_self_exe(exe, sizeof exe) || sw_path(joblog, sizeof joblog, "%s/joblog", sp->dir) ||
      sw_path(list, sizeof list, "%s/cases.txt", sp->dir) || sw_path(casearg, sizeof casearg, "%s/cases/{}", sp->dir) ||
      sw_path(home, sizeof home, "%s/.parallel", sp->dir) || sw_mkdirs(home))
    return 1;
  long j = jobs > 0 ? jobs : sp->jobs > 0 ? sp->jobs : ks_opt_cores();
  snprintf(jtext, sizeof jtext, "%ld", j);
  /* parallel's own files (will-cite, tmp) in DIR, not in the user's home */
  if (setenv("PARALLEL_HOME", home, 1)) return ks_cli_error("sweep: setenv: %s", strerror(errno));
  char *av[24];
  int n = 0;
  av[n++] = "parallel";
  av[n++] = "--will-cite";
  av[n++] = "--quote"; /* the command's words as they are (no shell) */
  av[n++] = "--joblog";
  av[n++] = joblog;
  av[n++] = "--jobs";
  av[n++] = jtext;
  if (resume) av[n++] = resume == 2 ? "--resume-failed" : "--resume";
  av[n++] = "--arg-file";
  av[n++] = list;
  av[n++] = exe;
  av[n++] = "sweep";
  av[n++] = "--run-case";
  av[n++] = casearg;
  av[n] = NULL;
  int status, start_errno, timed_out;
  if (sw_spawn_wait(av, NULL, NULL, 0, &status, &start_errno, &timed_out, NULL))
    return ks_cli_error("sweep: cannot run GNU parallel ('parallel', Debian package parallel): %s",
                        strerror(start_errno));
  long ok, failed;
  sw_count_results(sp, &ok, &failed);
  long missing = sp->ncase - ok - failed;
  if (status > 100 && !failed)
    return ks_cli_error("sweep: GNU parallel failed (exit status %d); its joblog: %s", status, joblog);
  if (failed || missing)
    return ks_cli_error("sweep: %ld cases in %s: %ld ok, %ld failed, %ld did not run (kanesim sweep %s --collect: "
                        "the table with the errors)", sp->ncase, sp->dir, ok, failed, missing, sp->file);
  printf("sweep: %ld cases in %s, all ran (kanesim sweep %s --collect: the table)\n", sp->ncase, sp->dir, sp->file);
  return 0;
}

/* Append a line to the script text s (cap bytes, *len used); -1 if it does not fit. */
static int add_line(char *s, size_t cap, size_t *len, const char *line) {
  size_t n = strlen(line);
  if (*len + n + 2 > cap) return -1;
  memcpy(s + *len, line, n);
  *len += n;
  s[(*len)++] = '\n';
  s[*len] = '\0';
  return 0;
}

/* The array's index list: 0-N for every case, else (resume) the cases without a result, and
 * (resume 2) those whose result is not ok ("" if none). */
static char *array_list(const sw_spec *sp, int resume) {
  size_t cap = 64 + (size_t)sp->ncase * 8, len = 0;
  char *s = malloc(cap);
  if (!s) return NULL;
  s[0] = '\0';
  if (!resume) {
    snprintf(s, cap, "0-%ld", sp->ncase - 1);
    return s;
  }
  for (long k = 0; k < sp->ncase; k++) {
    char d[PATH_MAX], p[PATH_MAX + 16];
    if (sw_case_dir(sp, k, d, sizeof d) || sw_path(p, sizeof p, "%s/result.json", d)) continue;
    if (resume == 1 && !access(p, F_OK)) continue;
    if (resume == 2) {
      char msg[64];
      json_t *r = sw_read_json(p, msg, sizeof msg);
      const char *st = json_string_value(json_object_get(r, "status"));
      int ok = st && !strcmp(st, "ok");
      json_decref(r);
      if (ok) continue;
    }
    len += (size_t)snprintf(s + len, cap - len, len ? ",%ld" : "%ld", k);
  }
  return s;
}

/* Write the job-array script (sweep_launch.h). */
int sw_launch_slurm(const sw_spec *sp, int resume, int submit) {
  char exe[PATH_MAX], script[PATH_MAX], logs[PATH_MAX], line[2 * PATH_MAX + 256];
  if (sw_self_exe(exe, sizeof exe) || sw_path(script, sizeof script, "%s/sweep.sbatch", sp->dir) ||
      sw_path(logs, sizeof logs, "%s/slurm", sp->dir) || sw_mkdirs(logs))
    return 1;
  if (strpbrk(sp->dir, " \t\n'\"%\\"))
    return ks_cli_error("sweep: --slurm: the directory '%s' has a space, quote or %% (sbatch's #SBATCH lines cannot "
                        "quote it); choose another dir", sp->dir);
  char *arr = array_list(sp, resume);
  if (!arr) return ks_cli_error("sweep: out of memory");
  if (!*arr) {
    free(arr);
    printf("sweep: every case of %s has a result; nothing to submit\n", sp->dir);
    return 0;
  }
  size_t cap = strlen(arr) + 16384, len = 0;
  char *s = malloc(cap);
  int bad = !s;
  if (s) s[0] = '\0';
  snprintf(line, sizeof line, "#!/bin/sh\n# %ld cases of %s as a SLURM job array (written by kanesim sweep --slurm).\n"
           "# Submit: sbatch %s; then: kanesim sweep %s --collect", sp->ncase, sp->file, script, sp->file);
  bad = bad || add_line(s, cap, &len, line) || add_line(s, cap, &len, "#SBATCH --job-name=kanesim-sweep");
  bad = bad || add_line(s, cap, &len, "#SBATCH --ntasks=1");
  char *arrline = malloc(strlen(arr) + 32);
  if (arrline) sprintf(arrline, "#SBATCH --array=%s", arr);
  bad = bad || !arrline || add_line(s, cap, &len, arrline);
  free(arrline);
  snprintf(line, sizeof line, "#SBATCH --output=%s/%%A_%%a.log", logs);
  bad = bad || add_line(s, cap, &len, line);
  json_t *sl = sp->slurm;
  long cpus = json_is_integer(json_object_get(sl, "cpus_per_task")) ? (long)json_integer_value(json_object_get(sl, "cpus_per_task")) : 1;
  snprintf(line, sizeof line, "#SBATCH --cpus-per-task=%ld", cpus);
  bad = bad || add_line(s, cap, &len, line);
  static const char *const words[][2] = {{"partition", "partition"}, {"time", "time"}, {"mem", "mem"},
                                         {"account", "account"},     {"qos", "qos"}};
  for (int i = 0; i < 5 && !bad; i++) {
    const char *v = json_string_value(json_object_get(sl, words[i][0]));
    if (!v) continue;
    snprintf(line, sizeof line, "#SBATCH --%s=%s", words[i][1], v);
    bad = add_line(s, cap, &len, line);
  }
  size_t i;
  json_t *o;
  json_array_foreach(json_object_get(sl, "options"), i, o) {
    snprintf(line, sizeof line, "#SBATCH %s", json_string_value(o));
    bad = bad || add_line(s, cap, &len, line);
  }
  snprintf(line, sizeof line, "case=$(printf '%%0%dd' \"$SLURM_ARRAY_TASK_ID\")", sw_case_width(sp->ncase));
  bad = bad || add_line(s, cap, &len, line);
  line[0] = '\0';
  strcat(line, "exec ");
  bad = bad || sw_shell_quote(line, sizeof line, exe);
  strcat(line, " sweep --run-case ");
  char casedir[PATH_MAX + 16];
  snprintf(casedir, sizeof casedir, "%s/cases/", sp->dir);
  bad = bad || sw_shell_quote(line, sizeof line, casedir);
  if (!bad && strlen(line) + 10 < sizeof line) strcat(line, "\"$case\"");
  bad = bad || add_line(s, cap, &len, line);
  free(arr);
  if (bad) {
    free(s);
    return ks_cli_error("sweep: %s: the script does not fit in memory", script);
  }
  int rc = sw_write_file(script, s, len);
  free(s);
  if (rc) return 1;
  if (sp->ncase > 1001 && !resume)
    ks_cli_warning("sweep: %ld cases: SLURM's default MaxArraySize is 1001 (array indices 0..1000); a larger array "
                   "needs MaxArraySize in slurm.conf", sp->ncase);
  if (!submit) {
    printf("%s\n", script);
    return 0;
  }
  char *av[] = {"sbatch", "--parsable", script, NULL};
  int status, start_errno, timed_out;
  fflush(stdout);
  if (sw_spawn_wait(av, NULL, NULL, 0, &status, &start_errno, &timed_out, NULL))
    return ks_cli_error("sweep: cannot run sbatch: %s", strerror(start_errno));
  if (status) return ks_cli_error("sweep: sbatch %s failed (exit status %d)", script, status);
  return 0;
}
