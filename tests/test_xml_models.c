/* The URDF and MJCF importers (lib/src/scene/xml_model.c, urdf.c, mjcf.c) on
 * models written here: deep nesting, the names of unnamed elements, inertia
 * from geoms, orientations and the compiler's angle settings, URDF axes, roots,
 * merged massless links, loop joints and the kanesim: extension, keyframes,
 * and the one-line errors of models the importers refuse.
 *   test_xml_models  */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "testutil.h"

#define PI 3.14159265358979323846

/* Load text (fails the test on an error). */
static ks_scene *load(const char *text) {
  ks_scene *s = NULL;
  ks_error err = {0};
  if (ks_scene_load_string(text, "<test>", &s, &err)) {
    CHECK(0, "load: %s", err.text);
    return NULL;
  }
  return s;
}

/* Loading text fails with one line "<test>:LINE:COL: ..." at place, containing what. */
static void refused(const char *text, const char *place, const char *what) {
  ks_scene *s = NULL;
  ks_error err = {0};
  int rc = ks_scene_load_string(text, "<test>", &s, &err);
  char head[64];
  snprintf(head, sizeof head, "<test>:%s: ", place);
  CHECK(rc == KS_ERR_SCENE && !s, "accepted (rc %d), expected '%s'", rc, what);
  CHECK(!strncmp(err.text, head, strlen(head)), "not at %s: %s", place, err.text);
  CHECK(strstr(err.text, what) != NULL, "no '%s' in: %s", what, err.text);
  CHECK(!strchr(err.text, '\n'), "more than one line: %s", err.text);
  ks_scene_free(&s);
}

/* |a - b| <= tol for n values. */
static int near(const double *a, const double *b, int n, double tol) {
  for (int i = 0; i < n; i++)
    if (!(fabs(a[i] - b[i]) <= tol)) return 0;
  return 1;
}

/* Append printf-style text to a growing buffer. */
static void add(char **buf, size_t *len, size_t *cap, const char *fmt, ...) __attribute__((format(printf, 4, 5)));
static void add(char **buf, size_t *len, size_t *cap, const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  char tmp[512];
  int n = vsnprintf(tmp, sizeof tmp, fmt, ap);
  va_end(ap);
  if (*len + (size_t)n + 1 > *cap) {
    *cap = 2 * (*cap + (size_t)n + 1);
    *buf = realloc(*buf, *cap);
  }
  memcpy(*buf + *len, tmp, (size_t)n + 1);
  *len += (size_t)n;
}

/* An MJCF chain of depth bodies, each nested in the one before, unnamed, on hinges about y. */
static char *deep_chain(int depth) {
  char *b = NULL;
  size_t len = 0, cap = 0;
  add(&b, &len, &cap, "%s", "<mujoco><worldbody>\n");
  for (int i = 0; i < depth; i++)
    add(&b, &len, &cap, "%s", "<body pos=\"0 0 -0.1\"><joint axis=\"0 1 0\"/><inertial pos=\"0 0 -0.05\" mass=\"0.1\" diaginertia=\"1e-4 1e-4 1e-6\"/>\n");
  for (int i = 0; i < depth; i++) add(&b, &len, &cap, "%s", "</body>");
  add(&b, &len, &cap, "%s", "\n</worldbody></mujoco>\n");
  return b;
}

/* 1000 nested bodies load, name themselves, stand where the nesting puts them and compile; 20000 load. */
static void test_deep(void) {
  char *text = deep_chain(1000);
  ks_scene *s = load(text);
  free(text);
  if (!s) return;
  CHECK(s->nbody == 1000 && s->njoint == 1000, "%d bodies, %d joints", s->nbody, s->njoint);
  CHECK(!strcmp(s->bodies[0].name, "body_1") && !strcmp(s->bodies[999].name, "body_1000"), "body names %s .. %s",
        s->bodies[0].name, s->bodies[999].name);
  CHECK(!strcmp(s->joints[999].name, "body_1000_joint0") && s->joints[999].parent == 998, "joint %s, parent %d",
        s->joints[999].name, s->joints[999].parent);
  CHECK(fabs(s->bodies[999].position[2] - (-100.05)) < 1e-9, "last body at z = %.17g", s->bodies[999].position[2]);
  ks_model *m = NULL;
  ks_error err = {0};
  CHECK(!ks_model_compile(s, &m, &err), "compile: %s", err.text);
  if (m) CHECK(m->ndof == 1000, "dof %d", m->ndof);
  ks_model_free(&m);
  ks_scene_free(&s);
  text = deep_chain(20000);
  s = load(text);
  free(text);
  CHECK(s && s->nbody == 20000, "20000 nested bodies");
  ks_scene_free(&s);
}

/* The names of unnamed elements: body_<id>, <body>_joint0, <body>_weld, connect_<k> / weld_<k>
 * (k counting every equality); a generated name taken by a named element is a duplicate. */
static void test_names(void) {
  ks_scene *s = load("<mujoco><worldbody>"
                     "<body><joint/><inertial mass=\"1\" diaginertia=\"1 1 1\"/>"
                     "<body name=\"b\" pos=\"1 0 0\"><inertial mass=\"1\" diaginertia=\"1 1 1\"/></body></body>"
                     "<body pos=\"0 1 0\"><freejoint/><inertial mass=\"1\" diaginertia=\"1 1 1\"/></body>"
                     "</worldbody><equality><joint joint1=\"x\"/><connect body1=\"b\" body2=\"body_3\" anchor=\"0 0 0\"/>"
                     "<weld body1=\"body_1\" body2=\"body_3\"/></equality></mujoco>");
  if (!s) return;
  const char *want[] = {"body_1_joint0", "b_weld", "body_3_joint0", "connect_1", "weld_2"};
  CHECK(s->nbody == 3 && s->njoint == 5, "%d bodies, %d joints", s->nbody, s->njoint);
  for (int i = 0; i < 5 && i < s->njoint; i++) CHECK(!strcmp(s->joints[i].name, want[i]), "joint %d is %s", i, s->joints[i].name);
  if (s->njoint == 5) {
    CHECK(s->joints[1].type == KS_JOINT_FIXED && s->joints[2].type == KS_JOINT_FREE, "weld and free types");
    CHECK(s->joints[3].type == KS_JOINT_SPHERICAL && s->joints[4].type == KS_JOINT_FIXED, "connect and weld types");
    const double q0[7] = {0, 1, 0, 1, 0, 0, 0};
    CHECK(near(s->joints[2].q0, q0, 7, 0), "free joint q0: the body's pose");
  }
  CHECK(s->nwarning == 1, "%d warnings (the equality <joint> only)", s->nwarning);
  ks_scene_free(&s);
  refused("<mujoco><worldbody><body name=\"body_2\"><inertial mass=\"1\" diaginertia=\"1 1 1\"/>\n"
          "<body><inertial mass=\"1\" diaginertia=\"1 1 1\"/></body></body></worldbody></mujoco>",
          "2:1", "duplicate body name 'body_2' (also line 1)");
}

/* Inertia from geoms: sphere, box, cylinder, capsule by fromto, and two spheres combined. */
static void test_geoms(void) {
  ks_scene *s = load("<mujoco><worldbody>"
                     "<body><geom size=\"0.1\"/></body>"
                     "<body><geom type=\"box\" size=\"0.1 0.2 0.3\" mass=\"2\"/></body>"
                     "<body><geom type=\"cylinder\" size=\"0.1 0.5\" density=\"500\"/></body>"
                     "<body><geom type=\"capsule\" size=\"0.1\" fromto=\"0 0 0 1 0 0\"/></body>"
                     "<body><geom size=\"0.1\" pos=\"1 0 0\" mass=\"1\"/><geom size=\"0.1\" pos=\"-1 0 2\" mass=\"1\"/></body>"
                     "</worldbody></mujoco>");
  if (!s) return;
  const double r = 0.1, ms = 1000 * 4.0 / 3 * PI * r * r * r;
  const double sphere[6] = {0.4 * ms * r * r, 0.4 * ms * r * r, 0.4 * ms * r * r, 0, 0, 0};
  CHECK(fabs(s->bodies[0].mass - ms) < 1e-12 && near(s->bodies[0].inertia, sphere, 6, 1e-15), "sphere");
  const double box[6] = {2.0 / 3 * (0.04 + 0.09), 2.0 / 3 * (0.01 + 0.09), 2.0 / 3 * (0.01 + 0.04), 0, 0, 0};
  CHECK(s->bodies[1].mass == 2 && near(s->bodies[1].inertia, box, 6, 1e-15), "box");
  const double mc = 500 * PI * r * r * 1.0;
  const double cyl[6] = {mc * (3 * r * r + 1) / 12, mc * (3 * r * r + 1) / 12, mc * r * r / 2, 0, 0, 0};
  CHECK(fabs(s->bodies[2].mass - mc) < 1e-12 && near(s->bodies[2].inertia, cyl, 6, 1e-14), "cylinder");
  /* capsule along x from 0 to 1: centre (0.5, 0, 0), its axis (the cylinder's z) along x */
  const double mcc = 1000 * PI * r * r * 1.0, msc = ms, H = 1;
  const double ax = 0.5 * mcc * r * r + 0.4 * msc * r * r;
  const double tr = mcc * (3 * r * r + H * H) / 12 + msc * (0.4 * r * r + 0.375 * r * H + 0.25 * H * H);
  const double cap[6] = {ax, tr, tr, 0, 0, 0};
  CHECK(fabs(s->bodies[3].mass - (mcc + msc)) < 1e-12 && near(s->bodies[3].inertia, cap, 6, 1e-12),
        "capsule: %.17g %.17g %.17g", s->bodies[3].inertia[0], s->bodies[3].inertia[1], s->bodies[3].inertia[2]);
  const double pos3[3] = {0.5, 0, 0};
  CHECK(near(s->bodies[3].position, pos3, 3, 1e-15), "capsule mass centre");
  /* two 1 kg spheres at (1,0,0) and (-1,0,2): centre (0,0,1), d = (+-1, 0, -+1) */
  const double s2 = 0.4 * r * r, two[6] = {2 * s2 + 2, 2 * s2 + 4, 2 * s2 + 2, 0, 2, 0};
  const double pos4[3] = {0, 0, 1};
  CHECK(s->bodies[4].mass == 2 && near(s->bodies[4].inertia, two, 6, 1e-14) && near(s->bodies[4].position, pos4, 3, 1e-15),
        "two spheres: %.17g %.17g %.17g %.17g %.17g %.17g", s->bodies[4].inertia[0], s->bodies[4].inertia[1],
        s->bodies[4].inertia[2], s->bodies[4].inertia[3], s->bodies[4].inertia[4], s->bodies[4].inertia[5]);
  ks_scene_free(&s);
}

/* Body orientations: euler in degrees by default, radians by <compiler>, the eulerseq
 * (lower case: moving axes, post-multiplied; upper case: fixed axes), axisangle, zaxis. */
static void test_orientations(void) {
  const double h = sqrt(0.5);
  struct {
    const char *compiler, *attr;
    double q[4];
  } cases[] = {{"", "euler=\"90 0 0\"", {h, h, 0, 0}},
               {"<compiler angle=\"radian\"/>", "euler=\"1.5707963267948966 0 0\"", {h, h, 0, 0}},
               /* moving z then y: Rz(90) Ry(90) = (h,0,0,h)(h,0,h,0) = (0.5, -0.5, 0.5, 0.5) */
               {"<compiler eulerseq=\"zyx\"/>", "euler=\"90 90 0\"", {0.5, -0.5, 0.5, 0.5}},
               /* fixed Z then Y: Ry(90) Rz(90) = (h,0,h,0)(h,0,0,h) = (0.5, 0.5, 0.5, 0.5) */
               {"<compiler eulerseq=\"ZYX\"/>", "euler=\"90 90 0\"", {0.5, 0.5, 0.5, 0.5}},
               {"", "axisangle=\"0 0 2 180\"", {0, 0, 0, 1}},
               {"", "zaxis=\"0 -1 0\"", {h, h, 0, 0}},
               {"", "quat=\"2 0 0 0\"", {1, 0, 0, 0}}};
  for (size_t i = 0; i < sizeof cases / sizeof cases[0]; i++) {
    char text[512];
    snprintf(text, sizeof text, "<mujoco>%s<worldbody><body %s><freejoint/><inertial mass=\"1\" diaginertia=\"1 1 1\"/></body></worldbody></mujoco>",
             cases[i].compiler, cases[i].attr);
    ks_scene *s = load(text);
    if (!s) continue;
    CHECK(near(s->bodies[0].rotation, cases[i].q, 4, 1e-15), "%s %s: rotation %.17g %.17g %.17g %.17g", cases[i].compiler,
          cases[i].attr, s->bodies[0].rotation[0], s->bodies[0].rotation[1], s->bodies[0].rotation[2], s->bodies[0].rotation[3]);
    ks_scene_free(&s);
  }
  refused("<mujoco><worldbody>\n<body quat=\"1 0 0 0\" euler=\"0 0 0\"/></worldbody></mujoco>", "2:1",
          "attributes quat and euler both give the orientation");
}

/* Keyframe: the first key's qpos / qvel by joint, in body order, a ball's quaternion normalised. */
static void test_keyframe(void) {
  ks_scene *s = load("<mujoco><worldbody><body><joint type=\"slide\" axis=\"1 0 0\"/><inertial mass=\"1\" diaginertia=\"1 1 1\"/>"
                     "<body><joint type=\"ball\"/><inertial mass=\"1\" diaginertia=\"1 1 1\"/></body></body></worldbody>"
                     "<keyframe><key qpos=\"0.5 0 2 0 0\" qvel=\"1 0 0 3\"/><key qpos=\"9 1 0 0 0\"/></keyframe></mujoco>");
  if (!s) return;
  const double q1[4] = {0, 1, 0, 0}, u1[3] = {0, 0, 3};
  CHECK(s->joints[0].q0[0] == 0.5 && s->joints[0].u0[0] == 1, "slide q0 %g u0 %g", s->joints[0].q0[0], s->joints[0].u0[0]);
  CHECK(near(s->joints[1].q0, q1, 4, 0) && near(s->joints[1].u0, u1, 3, 0), "ball q0 / u0");
  CHECK(s->nwarning == 1, "%d warnings (the second key)", s->nwarning);
  ks_scene_free(&s);
  refused("<mujoco><worldbody><body><joint/><inertial mass=\"1\" diaginertia=\"1 1 1\"/></body></worldbody>\n"
          "<keyframe><key qpos=\"1 2\"/></keyframe></mujoco>",
          "2:11", "attribute qpos has 2 numbers; the model has 1 position coordinates (nq)");
}

/* URDF: a general axis, a floating or fixed root, a massless link merged, a loop joint. */
static void test_urdf(void) {
  static const char *const base =
      "<robot name=\"r\">%s"
      "<link name=\"base\"><inertial><origin xyz=\"0 0 0.1\"/><mass value=\"2\"/><inertia ixx=\"1\" iyy=\"1\" izz=\"1\"/></inertial></link>"
      "<link name=\"tool\"/>"
      "<link name=\"arm\"><inertial><mass value=\"1\"/><inertia ixx=\"1\" iyy=\"1\" izz=\"1\"/></inertial></link>"
      "<joint name=\"mount\" type=\"fixed\"><parent link=\"base\"/><child link=\"tool\"/><origin xyz=\"1 0 0\" rpy=\"0 0 1.5707963267948966\"/></joint>"
      "<joint name=\"pin\" type=\"revolute\"><parent link=\"tool\"/><child link=\"arm\"/><origin xyz=\"0 2 0\"/><axis xyz=\"1 1 1\"/></joint>"
      "%s</robot>";
  char text[4096];
  snprintf(text, sizeof text, base, "", "");
  ks_scene *s = load(text);
  if (s) {
    CHECK(s->nbody == 2 && s->njoint == 2, "%d bodies, %d joints (tool merged)", s->nbody, s->njoint);
    CHECK(!strcmp(s->joints[0].name, "base_floating") && s->joints[0].type == KS_JOINT_FREE && s->joints[0].parent == -1,
          "the floating root joint: %s", s->joints[0].name);
    const ks_scene_joint *j = &s->joints[1];
    CHECK(!strcmp(j->name, "pin") && j->parent == 0 && j->child == 1, "pin on base");
    /* on base: (1,0,0) + Rz(90)(0,2,0) - com (0,0,0.1) = (-1, 0, -0.1); z of the frame along Rz(90)(1,1,1)/sqrt3 */
    const double pp[3] = {-1, 0, -0.1}, ax[3] = {-1 / sqrt(3), 1 / sqrt(3), 1 / sqrt(3)};
    double R[9] = {0}, z[3];
    CHECK(near(j->parent_pos, pp, 3, 1e-15), "pin parent position %g %g %g", j->parent_pos[0], j->parent_pos[1], j->parent_pos[2]);
    {
      const double *q = j->parent_rot;
      double w = q[0], x = q[1], y = q[2], zz = q[3];
      R[2] = 2 * (x * zz + w * y), R[5] = 2 * (y * zz - w * x), R[8] = 1 - 2 * (x * x + y * y);
      z[0] = R[2], z[1] = R[5], z[2] = R[8];
    }
    CHECK(near(z, ax, 3, 1e-15), "pin frame z %g %g %g", z[0], z[1], z[2]);
    CHECK(fabs(s->gravity[2] + 9.81) == 0 && s->gravity[0] == 0, "gravity -z 9.81");
    ks_scene_free(&s);
  }
  snprintf(text, sizeof text, base, "<kanesim:root type=\"fixed\"/><kanesim:gravity xyz=\"0 -1 0\"/>",
           "<kanesim:initial joint=\"pin\" q0=\"0.25\" u0=\"-1\"/><kanesim:simulation t_end=\"3\" dt_out=\"0.5\"/>");
  s = load(text);
  if (s) {
    CHECK(!strcmp(s->joints[0].name, "base_fixed") && s->joints[0].type == KS_JOINT_FIXED, "fixed root: %s", s->joints[0].name);
    CHECK(s->joints[1].q0[0] == 0.25 && s->joints[1].u0[0] == -1 && s->joints[1].has_q0, "initial");
    CHECK(s->gravity[1] == -1 && s->t_end == 3 && s->dt_out == 0.5 && s->has_t_end, "gravity and simulation");
    CHECK(s->nwarning == 0, "%d warnings (a revolute joint without <limit> is none)", s->nwarning);
    ks_scene_free(&s);
  }
  /* a parallelogram four-bar: world, crank, coupler, rocker in a chain, the rocker's tip closed to the
   * world by a loop joint; the rates consistent (the coupler translates), the loop joint's too */
  s = load("<robot name=\"fourbar\">"
           "<link name=\"world\"/>"
           "<link name=\"crank\"><inertial><origin xyz=\"0.5 0 0\"/><mass value=\"1\"/><inertia ixx=\"1e-4\" iyy=\"0.0834\" izz=\"0.0834\"/></inertial></link>"
           "<link name=\"coupler\"><inertial><origin xyz=\"0 1 0\"/><mass value=\"1\"/><inertia ixx=\"0.3334\" iyy=\"1e-4\" izz=\"0.3334\"/></inertial></link>"
           "<link name=\"rocker\"><inertial><origin xyz=\"-0.5 0 0\"/><mass value=\"1\"/><inertia ixx=\"1e-4\" iyy=\"0.0834\" izz=\"0.0834\"/></inertial></link>"
           "<joint name=\"a\" type=\"continuous\"><parent link=\"world\"/><child link=\"crank\"/><axis xyz=\"0 0 1\"/></joint>"
           "<joint name=\"b\" type=\"continuous\"><parent link=\"crank\"/><child link=\"coupler\"/><origin xyz=\"1 0 0\"/><axis xyz=\"0 0 1\"/></joint>"
           "<joint name=\"c\" type=\"continuous\"><parent link=\"coupler\"/><child link=\"rocker\"/><origin xyz=\"0 2 0\"/><axis xyz=\"0 0 1\"/></joint>"
           "<kanesim:loop_joint name=\"d\" type=\"revolute\"><parent link=\"rocker\"/><child link=\"world\"/>"
           "<parent_origin xyz=\"-1 0 0\"/><child_origin xyz=\"0 2 0\"/><axis xyz=\"0 0 1\"/></kanesim:loop_joint>"
           "<kanesim:initial joint=\"a\" u0=\"1\"/><kanesim:initial joint=\"b\" u0=\"-1\"/>"
           "<kanesim:initial joint=\"c\" u0=\"1\"/><kanesim:initial joint=\"d\" u0=\"-1\"/>"
           "</robot>");
  if (s) {
    ks_model *m = NULL;
    ks_error err = {0};
    CHECK(s->njoint == 4 && !strcmp(s->joints[3].name, "d") && s->joints[3].child == -1, "the loop joint");
    CHECK(!ks_model_compile(s, &m, &err), "compile: %s", err.text);
    if (m) {
      int closures = 0;
      for (int j = 0; j < m->njoint; j++) closures += !m->joint_in_tree[j];
      CHECK(closures == 1 && m->ndof == 1, "%d closures, %d dof", closures, m->ndof);
      CHECK(!(m->adjust_joint >= 0 && m->max_adjustment > 1e-10), "the loop was not closed: adjustment %g",
            m->max_adjustment);
    }
    ks_model_free(&m);
    ks_scene_free(&s);
  }
}

/* Models the importers refuse, each with its one line at the element. */
static void test_refused(void) {
  refused("<sdf version=\"1.6\"/>", "1:1", "unknown root element <sdf>");
  refused("<robot>\n<link name=\"a\"/></robot>", "2:1", "root link 'a' has no mass");
  refused("<robot><link name=\"world\"/>\n<link name=\"a\"/><joint name=\"j\" type=\"prismatic\"><parent link=\"world\"/>"
          "<child link=\"a\"/></joint></robot>",
          "2:1", "link 'a' has no mass but moves on prismatic joint 'j'");
  refused("<robot><link name=\"a\"><inertial><mass value=\"1\"/><inertia ixx=\"1\" iyy=\"1\" izz=\"1\"/></inertial></link>\n"
          "<link name=\"world\"/><joint name=\"j\" type=\"fixed\"><parent link=\"a\"/><child link=\"world\"/></joint></robot>",
          "2:21", "link 'world' is the ground: it cannot be the child of joint 'j'");
  refused("<robot><link name=\"a\"><inertial><mass value=\"1\"/>\n<inertia ixx=\"1\" iyy=\"1\" izz=\"3\"/></inertial></link></robot>",
          "2:1", "break the triangle inequality");
  refused("<mujoco><worldbody><body><inertial mass=\"1\" diaginertia=\"1 1 1\"/>\n<body><freejoint/>"
          "<inertial mass=\"1\" diaginertia=\"1 1 1\"/></body></body></worldbody></mujoco>",
          "2:7", "a free joint must be on a body of <worldbody>");
  refused("<mujoco><worldbody><body><joint/>\n<joint/><inertial mass=\"1\" diaginertia=\"1 1 1\"/></body></worldbody></mujoco>",
          "1:20", "body 'body_1' has the joints hinge (line 1), hinge (line 2): kanesim imports several joints");
  refused("<mujoco><worldbody>\n<body><joint/></body></worldbody></mujoco>", "2:1", "body 'body_1' has no mass");
  refused("<mujoco><worldbody><body><inertial mass=\"1\"\n diaginertia=\"1 1 nan\"/></body></worldbody></mujoco>", "1:26",
          "not a finite number");
  refused("<mujoco><include file=\"no_such_file_x.xml\"/></mujoco>", "1:9", "cannot read included file");
  refused("<mujoco>\n<worldbody><body><joint/><inertial mass=\"1\" diaginertia=\"1 1 1\"/></body></worldbody>"
          "<equality><connect body1=\"body_1\"/></equality></mujoco>",
          "2:95", "required attribute 'anchor' is missing");
  refused("<mujoco><worldbody>\n<body name=\"a,b\"><inertial mass=\"1\" diaginertia=\"1 1 1\"/></body></worldbody></mujoco>",
          "2:1", "contains a comma");
  refused("<robot><link name=\"world\"/>\n<link name=\"world\"/></robot>", "2:1", "duplicate link name 'world' (also line 1)");
}

int main(void) {
  test_deep();
  test_names();
  test_geoms();
  test_orientations();
  test_keyframe();
  test_urdf();
  test_refused();
  if (tu_failures) fprintf(stderr, "%d failure(s)\n", tu_failures);
  else printf("test_xml_models: all passed\n");
  return tu_failures ? 1 : 0;
}
