/* The public structure report (sim/report.c, ks_model_report) is what
 * `kanesim check` prints: for every app scene and four generators the
 * report's text equals the CLI's stdout byte for byte; the rhombic
 * linkage's report has the paper's counts (3 dependent out-of-plane rows of
 * the closure pin, 1 dof) in the CONTRACT's key order; a write error (a
 * read-only stream) is KS_ERR_IO.
 *
 *   test_report KANESIM_CLI SCENE_DIR TMPDIR */
#include <dirent.h>

#include "testutil.h"

#include "kanesim/sim.h"

/* The report of the scene at path against `cli check path`. */
static void compare(const char *cli, const char *path, const char *tmp) {
  ks_scene *sc;
  ks_model *m;
  if (tu_model_open(path, 1, &sc, &m)) return;
  char *mine = tu_strf("%s/report_lib.txt", tmp), *theirs = tu_strf("%s/report_cli.txt", tmp);
  FILE *f = fopen(mine, "w");
  CHECK(f && ks_model_report(m, f) == 0, "%s: report failed", path);
  if (f) fclose(f);
  char *cmd = tu_strf("'%s' check '%s' > '%s' 2>/dev/null", cli, path, theirs);
  CHECK(system(cmd) == 0, "%s: check failed", path);
  char *a = tu_slurp(mine), *b = tu_slurp(theirs);
  CHECK(a && b && !strcmp(a, b), "%s: the report differs from check's output:\n%s---\n%s", path, a ? a : "(none)",
        b ? b : "(none)");
  free(a); free(b); free(cmd); free(mine); free(theirs);
  ks_model_free(&m);
  ks_scene_free(&sc);
}

int main(int argc, char **argv) {
  if (argc < 4) return 2;
  const char *cli = argv[1], *dir = argv[2], *tmp = argv[3];
  DIR *d = opendir(dir);
  int n = 0;
  for (struct dirent *e; d && (e = readdir(d));) {
    size_t len = strlen(e->d_name);
    if (len < 6 || strcmp(e->d_name + len - 5, ".json")) continue;
    char *p = tu_strf("%s/%s", dir, e->d_name);
    compare(cli, p, tmp);
    free(p);
    n++;
  }
  if (d) closedir(d);
  CHECK(n >= 8, "%d app scenes", n);
  static const char *gens[4][2] = {{"chain", "5"}, {"fourbars", "13"}, {"rope", "3"}, {"ropeladder", "2"}};
  for (int g = 0; g < 4; g++) {
    char *p = tu_strf("%s/report_gen_%s.json", tmp, gens[g][0]);
    char *cmd = tu_strf("'%s' gen %s --n %s > '%s'", cli, gens[g][0], gens[g][1], p);
    CHECK(system(cmd) == 0, "gen %s failed", gens[g][0]);
    compare(cli, p, tmp);
    free(cmd);
    free(p);
  }
  ks_scene *sc;
  ks_model *m;
  char *p = tu_strf("%s/rhombic_linkage.json", dir);
  if (!tu_model_open(p, 1, &sc, &m)) {
    /* known answers (the CLI prints the same function, so compare with the paper too): the rhombic
     * linkage's 3 rods, 4 pins, 18 maximal coordinates, 20 rows of which the closure pin's 3 out-of-plane
     * ones are dependent, 1 dof, 1 loop block, planar; the CONTRACT's keys in its order */
    char *buf = NULL;
    size_t len = 0;
    FILE *mem = open_memstream(&buf, &len);
    CHECK(mem && ks_model_report(m, mem) == 0, "report into memory");
    if (mem) fclose(mem);
    static const char *want[] = {"bodies=3\n", "joints=4\n", "coordinates=18\n", "constraints=20\n", "redundant=3\n",
                                 "dof=1\n", "loop_blocks=1\n", "loop_closures=1\n", "formulation=", "integrator=",
                                 "planar=1\n", "redundant_row=pin3.fz\nredundant_row=pin3.mx\nredundant_row=pin3.my\n"};
    const char *at = buf ? buf : "";
    for (size_t k = 0; k < sizeof want / sizeof want[0]; k++) {
      const char *f = strstr(at, want[k]);
      CHECK(f && (f == buf || f[-1] == '\n'), "rhombic report: '%s' missing or out of order in:\n%s", want[k], buf ? buf : "");
      if (f) at = f + strlen(want[k]);
    }
    CHECK(buf && !strcmp(at, ""), "rhombic report: more after the redundant rows: '%s'", at);
    free(buf);
    FILE *ro = fopen("/dev/null", "r");
    CHECK(ro && ks_model_report(m, ro) == KS_ERR_IO, "a write error not reported");
    if (ro) fclose(ro);
    ks_model_free(&m);
    ks_scene_free(&sc);
  }
  free(p);
  return tu_result("report");
}
