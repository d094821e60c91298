/* The assembly's adjustment report (model/adjustment.c): which joint
 * coordinate and which joint rate moved, by how much, in the joint's unit.
 * The expected answers come from the mechanisms' closed-form geometry, not
 * from the library's kinematics. Checked:
 *   crank: four_bar.json with the rocker held at its q0 (1.4530 rad) and
 *     0.5 rad/s and the crank given 1.25 rad (the loop wants 60 degrees on
 *     that branch): assembly_q is crank_pin.q, |1.25 - θ| rad with θ the
 *     circle intersection nearest 1.25, and every other joint's change (from
 *     the same intersection) is smaller; assembly_u is the joint of the
 *     largest rate of the 2x2 velocity analysis at that pose, to 1e-9; the
 *     check lines (ks_model_report) and the warning (ks_model_adjustment_text)
 *     say the same with their units;
 *   velocity: four_bar.json as given (a closed loop) with the crank held at
 *     2 rad/s: q kept (assembly_q.joint -1, "q kept" in the warning, no
 *     assembly_q line in the report), assembly_u from the velocity analysis;
 *     unheld, the same crank rate still leaves q kept and moves u;
 *   slider: slider_crank.json with the crank held at 60 degrees and the slider
 *     given 0.4 m: assembly_q is guide.q in m, 0.4 - (0.1 cos θ + sqrt(0.3² -
 *     (0.1 sin θ)²)); with the crank held at 1 rad/s the largest rate among
 *     the rod's, the wrist's (rad/s) and the slider's (m/s over the length
 *     scale) by hand;
 *   quaternion: a rod on a spherical joint "ball" given a 0.4 rad twist about
 *     x that a revolute about z at the same point (the loop) forbids:
 *     assembly_q is ball.q1..q4, a 0.4 rad rotation angle (by the symmetry
 *     of the least change), unit rad, ncoord 4.
 *
 *   test_adjustment crank|velocity|slider|quaternion SCENE_DIR */
#define _POSIX_C_SOURCE 200809L /* open_memstream */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "testutil.h"

/* text with its first from replaced by to (malloc'd; NULL, counted as a failure, when from is absent). */
static char *replace(char *text, const char *from, const char *to) {
  char *at = text ? strstr(text, from) : NULL;
  CHECK(at != NULL, "'%s' not found in the scene", from);
  if (!at) {
    free(text);
    return NULL;
  }
  char *t = tu_strf("%.*s%s%s", (int)(at - text), text, to, at + strlen(from));
  free(text);
  return t;
}

/* An app scene's text with from[k] replaced by to[k] (k < n). */
static char *scene_with(const char *dir, const char *file, int n, const char *const *from, const char *const *to) {
  char *path = tu_strf("%s/%s", dir, file), *text = tu_slurp(path);
  CHECK(text != NULL, "cannot read %s", path);
  free(path);
  for (int k = 0; k < n && text; k++) text = replace(text, from[k], to[k]);
  return text;
}

/* ks_model_report's text (malloc'd). */
static char *report_text(const ks_model *m) {
  char *buf = NULL;
  size_t len = 0;
  FILE *f = open_memstream(&buf, &len);
  CHECK(f && ks_model_report(m, f) == 0, "report failed");
  if (f) fclose(f);
  return buf;
}

/* Whether the report has the line key=value. */
static int has_line(const char *report, const char *line) {
  size_t n = strlen(line);
  for (const char *p = report; p && *p; p = strchr(p, '\n') ? strchr(p, '\n') + 1 : NULL)
    if (!strncmp(p, line, n) && (p[n] == '\n' || !p[n])) return 1;
  return 0;
}

/* The reported adjustment a against the expected joint, coordinate name, unit and amount (to tol). */
static void expect(const ks_model *m, const ks_adjustment *a, int rate, const char *label, int joint, const char *at,
                   const char *unit, double amount, double tol) {
  char name[160];
  ks_adjustment_coord_name(m, a, rate, name, sizeof name);
  printf("%s: %s change %.17g %s at %s (joint %d); expected %.17g %s at %s (joint %d)\n", label, rate ? "u" : "q",
         a->amount, a->unit, name, a->joint, amount, unit, at, joint);
  CHECK(a->joint == joint, "%s: joint %d, expected %d", label, a->joint, joint);
  CHECK(!strcmp(name, at), "%s: coordinate %s, expected %s", label, name, at);
  CHECK(!strcmp(a->unit, unit), "%s: unit '%s', expected '%s'", label, a->unit, unit);
  CHECK(fabs(a->amount - amount) <= tol, "%s: amount %.17g, expected %.17g (tol %g)", label, a->amount, amount, tol);
  char *report = report_text(m), line[256];
  char c = rate ? 'u' : 'q';
  snprintf(line, sizeof line, "assembly_%c_at=%s", c, at);
  CHECK(has_line(report, line), "%s: no '%s' in the report:\n%s", label, line, report ? report : "");
  snprintf(line, sizeof line, "assembly_%c_unit=%s", c, unit);
  CHECK(has_line(report, line), "%s: no '%s' in the report:\n%s", label, line, report ? report : "");
  snprintf(line, sizeof line, "assembly_%c=%.6g", c, amount);
  CHECK(has_line(report, line), "%s: no '%s' in the report:\n%s", label, line, report ? report : "");
  free(report);
  char text[1024], want[256];
  CHECK(ks_model_adjustment_text(m, text, sizeof text) == 1, "%s: no warning", label);
  snprintf(want, sizeof want, "largest %c change %.3g %s%s at joint '%s' (%s)", c, amount, unit,
           strstr(at, "..") ? " (rotation angle)" : "", m->scene->joints[joint].name, at);
  CHECK(strstr(text, want) != NULL, "%s: warning '%s' lacks '%s'", label, text, want);
}

/* ---- the four-bar by hand: ground pivots O = (0,0), D = (1,0); crank 0.4, coupler 1, rocker 0.8 ---- */

/* Absolute angles of the four-bar's coupler (*pc) and crank (*p1) with the
 * rocker at pr: the crank tip on the circle |A| = 0.4 at distance 1 from the
 * rocker tip C, the solution nearest near. */
static void four_bar_from_rocker(double pr, double near, double *p1, double *pc) {
  double cx = 1 + 0.8 * cos(pr), cy = 0.8 * sin(pr), dc = hypot(cx, cy);
  double alpha = acos((0.16 + dc * dc - 1.0) / (2 * 0.4 * dc)), base = atan2(cy, cx);
  double a = base + alpha, b = base - alpha;
  *p1 = fabs(a - near) < fabs(b - near) ? a : b;
  *pc = atan2(cy - 0.4 * sin(*p1), cx - 0.4 * cos(*p1));
}

/* Rates of the crank (w1), coupler (wc), rocker (wr) at angles p1, pc, pr given one of them:
 * 0.4 w1 e⊥(p1) + wc e⊥(pc) = 0.8 wr e⊥(pr), e⊥(p) = (-sin p, cos p). given: 0 crank, 2 rocker. */
static void four_bar_rates(double p1, double pc, double pr, int given, double w, double *w1, double *wc,
                           double *wr) {
  /* unknowns x = (other driver, wc) of a 2x2 system */
  double a11, a12 = -sin(pc), a21, a22 = cos(pc), b1, b2;
  if (given == 0) { /* wc, wr unknown: wc e⊥(pc) - 0.8 wr e⊥(pr) = -0.4 w e⊥(p1) */
    a11 = 0.8 * sin(pr), a21 = -0.8 * cos(pr);
    b1 = 0.4 * w * sin(p1), b2 = -0.4 * w * cos(p1);
  } else { /* w1, wc unknown: 0.4 w1 e⊥(p1) + wc e⊥(pc) = 0.8 w e⊥(pr) */
    a11 = -0.4 * sin(p1), a21 = 0.4 * cos(p1);
    b1 = -0.8 * w * sin(pr), b2 = 0.8 * w * cos(pr);
  }
  double det = a11 * a22 - a12 * a21, x = (b1 * a22 - a12 * b2) / det, y = (a11 * b2 - a21 * b1) / det;
  *wc = y;
  if (given == 0) *w1 = w, *wr = x;
  else *w1 = x, *wr = w;
}

/* Joint rates of the four_bar.json joints (crank_pin, coupler_pin, rocker_pin, loop_pin) from absolute rates. */
static void four_bar_joint_rates(double w1, double wc, double wr, double u[4]) {
  u[0] = w1, u[1] = wc - w1, u[2] = wr, u[3] = wr - wc;
}

/* Index of the largest |x[i] - x0[i]| (amount in *d). */
static int largest(const double *x, const double *x0, int n, double *d) {
  int best = 0;
  *d = -1;
  for (int i = 0; i < n; i++)
    if (fabs(x[i] - x0[i]) > *d) *d = fabs(x[i] - x0[i]), best = i;
  return best;
}

static const char *const four_bar_joints[4] = {"crank_pin", "coupler_pin", "rocker_pin", "loop_pin"};
static const double four_bar_q0[4] = {1.0471975511965976, -0.58261799688322524, 1.4530116432395255,
                                      0.98843208892615309};

/* The crank given 1.25 rad with the rocker held: the crank moves back onto the loop. */
static void test_crank(const char *dir) {
  const char *from[2] = {"\"q0\": 1.0471975511965976, \"u0\": 0}", "\"q0\": 1.4530116432395255, \"u0\": 0}"};
  const char *to[2] = {"\"q0\": 1.25, \"u0\": 0}", "\"q0\": 1.4530116432395255, \"u0\": 0.5, \"hold\": true}"};
  char *text = scene_with(dir, "four_bar.json", 2, from, to);
  ks_scene *sc;
  ks_model *m;
  if (!text || tu_model_open(text, 0, &sc, &m)) {
    free(text);
    return;
  }
  double pr = four_bar_q0[2], p1, pc;
  four_bar_from_rocker(pr, 1.25, &p1, &pc);
  double q[4] = {p1, pc - p1, pr, pr - pc}, given[4] = {1.25, four_bar_q0[1], four_bar_q0[2], four_bar_q0[3]}, dq;
  int jq = largest(q, given, 4, &dq);
  printf("by hand: crank %.17g rad (60 deg: %.17g), coupler_pin %.17g, loop_pin %.17g\n", p1, four_bar_q0[0], q[1],
         q[3]);
  CHECK(jq == 0 && fabs(dq - (1.25 - (acos(-1.0) / 3))) < 1e-12, "by hand: the crank (%d) should move 1.25 - pi/3, got %.17g",
        jq, dq);
  expect(m, &m->assembly_q, 0, "crank", jq, "crank_pin.q", "rad", dq, 1e-9);
  double w1, wc, wr, u[4], u0[4] = {0, 0, 0.5, 0}, du;
  four_bar_rates(p1, pc, pr, 2, 0.5, &w1, &wc, &wr);
  four_bar_joint_rates(w1, wc, wr, u);
  int ju = largest(u, u0, 4, &du);
  printf("by hand: joint rates %.6g %.6g %.6g %.6g rad/s\n", u[0], u[1], u[2], u[3]);
  char at[64];
  snprintf(at, sizeof at, "%s.u", four_bar_joints[ju]);
  expect(m, &m->assembly_u, 1, "crank", ju, at, "rad/s", du, 1e-9);
  ks_model_free(&m);
  ks_scene_free(&sc);
  free(text);
}

/* A closed loop with a crank rate the others do not follow: only u moves. */
static void test_velocity(const char *dir) {
  const char *from[1] = {"\"q0\": 1.0471975511965976, \"u0\": 0}"};
  const char *held[1] = {"\"q0\": 1.0471975511965976, \"u0\": 2, \"hold\": true}"};
  const char *loose[1] = {"\"q0\": 1.0471975511965976, \"u0\": 2}"};
  for (int k = 0; k < 2; k++) {
    char *text = scene_with(dir, "four_bar.json", 1, from, k ? loose : held);
    ks_scene *sc;
    ks_model *m;
    if (!text || tu_model_open(text, 0, &sc, &m)) {
      free(text);
      continue;
    }
    const char *label = k ? "velocity, unheld" : "velocity, held";
    char wtext[1024], *report = report_text(m);
    int warned = ks_model_adjustment_text(m, wtext, sizeof wtext);
    printf("%s: %s\n", label, wtext);
    CHECK(m->assembly_q.joint == -1, "%s: q reported moved (%.3g at joint %d)", label, m->assembly_q.amount,
          m->assembly_q.joint);
    CHECK(warned && strstr(wtext, "least change: q kept, largest u change "), "%s: warning '%s'", label, wtext);
    CHECK(report && !strstr(report, "assembly_q"), "%s: an assembly_q line in\n%s", label, report ? report : "");
    free(report);
    if (k == 0) {
      double p1 = four_bar_q0[0], pc = p1 + four_bar_q0[1], pr = four_bar_q0[2], w1, wc, wr, u[4],
             u0[4] = {2, 0, 0, 0}, du;
      four_bar_rates(p1, pc, pr, 0, 2.0, &w1, &wc, &wr);
      four_bar_joint_rates(w1, wc, wr, u);
      int ju = largest(u, u0, 4, &du);
      printf("by hand: joint rates %.6g %.6g %.6g %.6g rad/s\n", u[0], u[1], u[2], u[3]);
      char at[64];
      snprintf(at, sizeof at, "%s.u", four_bar_joints[ju]);
      expect(m, &m->assembly_u, 1, label, ju, at, "rad/s", du, 1e-9);
    } else {
      CHECK(m->assembly_u.joint >= 0 && m->assembly_u.amount > 0.1 && !strcmp(m->assembly_u.unit, "rad/s"),
            "%s: u change %.3g %s at joint %d", label, m->assembly_u.amount, m->assembly_u.unit, m->assembly_u.joint);
    }
    ks_model_free(&m);
    ks_scene_free(&sc);
    free(text);
  }
}

/* The slider given 0.4 m with the crank held at 60 degrees and 1 rad/s: a length and a speed. */
static void test_slider(const char *dir) {
  const char *from[2] = {"\"q0\": 1.0471975511965976, \"u0\": 0}", "\"q0\": 0.33722813232690141, \"u0\": 0}"};
  const char *to[2] = {"\"q0\": 1.0471975511965976, \"u0\": 1, \"hold\": true}", "\"q0\": 0.4, \"u0\": 0}"};
  char *text = scene_with(dir, "slider_crank.json", 2, from, to);
  ks_scene *sc;
  ks_model *m;
  if (!text || tu_model_open(text, 0, &sc, &m)) {
    free(text);
    return;
  }
  /* crank r = 0.1, rod l = 0.3, slider on the x axis: x = r cos θ + sqrt(l² - (r sin θ)²) */
  double th = (acos(-1.0) / 3), r = 0.1, l = 0.3, s = r * sin(th), root = sqrt(l * l - s * s), x = r * cos(th) + root;
  expect(m, &m->assembly_q, 0, "slider", 3, "guide.q", "m", 0.4 - x, 1e-9);
  /* rates at ω = 1: the rod's absolute angle φ = -asin(r sin θ / l), φ' = -r cos θ / (l cos φ);
   * slider x' = -r sin θ - r² sin θ cos θ / root; joints rod_pin = φ' - 1, wrist_pin = -φ', guide = x' */
  double phi = -asin(s / l), dphi = -r * cos(th) / (l * cos(phi)), dx = -r * sin(th) - r * r * sin(th) * cos(th) / root;
  double u[3] = {fabs(dphi - 1), fabs(-dphi), fabs(dx) / m->length_scale};
  int ju = u[0] >= u[1] && u[0] >= u[2] ? 0 : u[1] >= u[2] ? 1 : 2;
  static const char *const at[3] = {"rod_pin.u", "wrist_pin.u", "guide.u"};
  printf("by hand: rod_pin %.6g rad/s, wrist_pin %.6g rad/s, guide %.6g m/s (length scale %g m)\n", dphi - 1, -dphi,
         dx, m->length_scale);
  expect(m, &m->assembly_u, 1, "slider", ju + 1, at[ju], ju == 2 ? "m/s" : "rad/s",
         ju == 2 ? fabs(dx) : u[ju], 1e-9);
  ks_model_free(&m);
  ks_scene_free(&sc);
  free(text);
}

/* A spherical joint given a twist the loop forbids: one rotation angle. */
static void test_quaternion(void) {
  double c = cos(0.2), s = sin(0.2); /* rotation about x by 0.4 rad */
  char *text = tu_strf(
      "{\"bodies\": [{\"name\": \"rod\", \"mass\": 1, \"inertia\": [0.001, 0.08, 0.08]}],\n"
      " \"joints\": [\n"
      "  {\"name\": \"ball\", \"type\": \"spherical\", \"parent\": \"ground\", \"child\": \"rod\",\n"
      "   \"child_frame\": {\"position\": [-0.5, 0, 0]}, \"q0\": [%.17g, %.17g, 0, 0]},\n"
      "  {\"name\": \"hinge\", \"type\": \"revolute\", \"parent\": \"ground\", \"child\": \"rod\",\n"
      "   \"child_frame\": {\"position\": [-0.5, 0, 0]}, \"q0\": 0}]}\n",
      c, s);
  ks_scene *sc;
  ks_model *m;
  if (tu_model_open(text, 0, &sc, &m)) {
    free(text);
    return;
  }
  expect(m, &m->assembly_q, 0, "quaternion", 0, "ball.q1..q4", "rad", 0.4, 1e-9);
  CHECK(m->assembly_q.ncoord == 4 && m->assembly_q.coord == 0, "quaternion: coord %d, ncoord %d",
        m->assembly_q.coord, m->assembly_q.ncoord);
  ks_model_free(&m);
  ks_scene_free(&sc);
  free(text);
}

int main(int argc, char **argv) {
  if (argc < 3) return 2;
  if (!strcmp(argv[1], "crank")) test_crank(argv[2]);
  else if (!strcmp(argv[1], "velocity")) test_velocity(argv[2]);
  else if (!strcmp(argv[1], "slider")) test_slider(argv[2]);
  else if (!strcmp(argv[1], "quaternion")) test_quaternion();
  else return 2;
  return tu_failures ? 1 : 0;
}
