/* MJCF import, the multibody subset (apps/scenes/FORMAT.md, "URDF and MJCF
 * models"): <worldbody> nesting of <body> (walked iteratively: any depth),
 * body pos and orientation (quat, euler, axisangle, xyaxes, zaxis with the
 * <compiler angle eulerseq> settings), <inertial> or the inertia of sphere,
 * capsule, cylinder, box and ellipsoid geoms, a body's joint (hinge, slide,
 * ball, free; none: welded; several: universal, cylindrical or planar when
 * they compose to one), <option gravity timestep>, the first
 * <keyframe><key qpos qvel> as the initial state, <equality> connect /
 * weld as hard loop-closure joints (spherical / fixed), <default> classes
 * (class, childclass) for the attributes read here, and <include>
 * (xml_expand_includes).
 *
 * A kanesim body's frame is the MJCF body frame moved to the mass centre
 * (the same axes). Names of unnamed elements: body_<id> (MuJoCo's body id,
 * 1 for the first <body> in document order), <body>_joint0 for a body's
 * joint (several: their names joined with '+', an unnamed one <body>_jointK),
 * <body>_weld for the fixed joint of a body without joints,
 * connect_<k> / weld_<k> (k: the equality's index, from 0, as MuJoCo's id). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/spatial.h"
#include "scene/xml_model.h"

#define MJCF_GRAVITY 9.81     /* MuJoCo's default: 0 0 -9.81 */
#define MJCF_DENSITY 1000.0   /* geom density default, kg/m^3 */

/* A <body>. */
typedef struct {
  xml_node *node;
  int parent;          /* index of the parent body, -1: the world */
  xml_pose local;      /* body frame in the parent's frame */
  xml_pose world;      /* body frame in world, the reference configuration */
  double com[3];       /* mass centre in the body frame */
  int joint;           /* its scene joint */
  int jtype;           /* the scene joint's kind (MJ_NONE ... MJ_PLANAR) */
  int nj;              /* its hinge and slide joint elements, in document order */
  int jkind[3];        /* (nj) MJ_HINGE or MJ_SLIDE */
  double jaxis[3][3];  /* (nj x 3) their unit axes in the body frame */
  int jq[3];           /* (nj) each one's coordinate in the scene joint's q and u */
  double q[4], w[3];   /* orientation (body -> world) and angular velocity (world) in the initial state */
} mj_body;

/* The import's state. */
typedef struct {
  xml_ctx *c;
  int degree;              /* <compiler angle>: 1 degrees (MuJoCo's default), 0 radians */
  char eulerseq[4];        /* <compiler eulerseq>, default "xyz" */
  int fromgeom;            /* <compiler inertiafromgeom>: 0 false, 1 true, 2 auto (default) */
  mj_body *bodies;
  int nbody;
  xml_name *by_name;       /* (nbody) sorted by name */
  xml_doc *doc;            /* the document (defaults add attributes to its elements) */
  struct mj_class *classes; /* (nclass) the <default> classes, the top-level one first */
  int nclass;
  xml_name *class_by_name; /* (nclass) sorted by name */
} mjcf;

/* Joint kinds of the subset. */
enum { MJ_NONE, MJ_HINGE, MJ_SLIDE, MJ_BALL, MJ_FREE, MJ_UNIVERSAL, MJ_CYLINDRICAL, MJ_PLANAR };
/* Joint elements in one body at most (planar: slide, slide, hinge). */
#define MJ_MAXJ 3
/* Tolerance of "perpendicular" and "the same axis" on unit axes. */
#define MJ_AXIS_TOL 1e-9

/* ---------------------------------------------------------------------------
 * Orientations.
 * ------------------------------------------------------------------------- */

/* The attributes that give an orientation: at most one on an element. */
static const char *const orientation_keys[5] = {"quat", "euler", "axisangle", "xyaxes", "zaxis"};

/* The orientation attributes of n (quat, euler, axisangle, xyaxes, zaxis; at most one) into q. */
static int read_orientation(mjcf *m, xml_node *n, double q[4]) {
  xml_ctx *c = m->c;
  static const char *const *keys = orientation_keys;
  const char *given = NULL;
  for (int k = 0; k < 5; k++)
    for (int i = 0; i < n->nattr; i++)
      if (!strcmp(n->attr[i].name, keys[k])) {
        if (given) return xml_fail(c, n, "attributes %s and %s both give the orientation: use one", given, keys[k]);
        given = keys[k];
      }
  q[0] = 1, q[1] = q[2] = q[3] = 0;
  if (!given) return KS_OK;
  double v[6];
  int rc;
  double unit = m->degree ? KS_PI / 180 : 1;
  if (!strcmp(given, "quat")) {
    if ((rc = xml_numbers(c, n, "quat", v, 4, 4, NULL, NULL))) return rc;
    memcpy(q, v, 4 * sizeof *v);
    if (xml_quat_unit(q)) return xml_fail(c, n, "attribute quat: the quaternion must not be zero");
  } else if (!strcmp(given, "euler")) {
    if ((rc = xml_numbers(c, n, "euler", v, 3, 3, NULL, NULL))) return rc;
    for (int i = 0; i < 3; i++) {
      char ax = m->eulerseq[i];
      double e[3] = {0, 0, 0}, r[4], t[4];
      e[(ax | 0x20) - 'x'] = 1;
      ks_quat_from_axis_angle(r, e, v[i] * unit);
      if (ax >= 'a') ks_quat_mul(t, q, r); /* axes moving with the frame: post-multiply */
      else ks_quat_mul(t, r, q);           /* fixed axes: pre-multiply */
      memcpy(q, t, sizeof t);
    }
    xml_quat_unit(q);
  } else if (!strcmp(given, "axisangle")) {
    if ((rc = xml_numbers(c, n, "axisangle", v, 4, 4, NULL, NULL))) return rc;
    double l = ks_vec3_norm(v);
    if (!(l > 1e-12)) return xml_fail(c, n, "attribute axisangle: the axis must not be zero");
    ks_vec3_scale(v, v, 1 / l);
    ks_quat_from_axis_angle(q, v, v[3] * unit);
    xml_quat_unit(q);
  } else if (!strcmp(given, "xyaxes")) {
    if ((rc = xml_numbers(c, n, "xyaxes", v, 6, 6, NULL, NULL))) return rc;
    double *x = v, *y = v + 3, z[3], R[9];
    double lx = ks_vec3_norm(x);
    if (!(lx > 1e-12)) return xml_fail(c, n, "attribute xyaxes: the x axis must not be zero");
    ks_vec3_scale(x, x, 1 / lx);
    ks_vec3_addscl(y, x, -ks_vec3_dot(x, y));
    double ly = ks_vec3_norm(y);
    if (!(ly > 1e-12)) return xml_fail(c, n, "attribute xyaxes: the y axis must not be parallel to x");
    ks_vec3_scale(y, y, 1 / ly);
    ks_vec3_cross(z, x, y);
    for (int i = 0; i < 3; i++) R[3 * i] = x[i], R[3 * i + 1] = y[i], R[3 * i + 2] = z[i];
    ks_mat_to_quat(q, R);
    xml_quat_unit(q);
  } else {
    if ((rc = xml_numbers(c, n, "zaxis", v, 3, 3, NULL, NULL))) return rc;
    double l = ks_vec3_norm(v);
    if (!(l > 1e-12)) return xml_fail(c, n, "attribute zaxis: the axis must not be zero");
    ks_vec3_scale(v, v, 1 / l);
    xml_quat_z_to(q, v);
    xml_quat_unit(q);
  }
  return KS_OK;
}

/* pos and orientation of n as a pose. */
static int read_pose(mjcf *m, xml_node *n, xml_pose *p) {
  *p = xml_pose_identity();
  int rc = xml_numbers(m->c, n, "pos", p->p, 3, 3, NULL, NULL);
  return rc ? rc : read_orientation(m, n, p->q);
}

/* ---------------------------------------------------------------------------
 * Mass properties.
 * ------------------------------------------------------------------------- */

/* Accumulated mass properties: mass, first moment, inertia about the body
 * origin; the first part's own centre and inertia (taken as they are when it
 * is the only part: no round-off from moving the inertia there and back). */
typedef struct {
  double m, mc[3], I[6];
  int n;
  double c1[3], I1[6];
} mass_sum;

/* Add a part of mass mass, centre p, inertia Ic (about its centre, tensor
 * [Ixx Iyy Izz Ixy Ixz Iyz] in its axes), rotated by q into body axes. */
static void mass_add(mass_sum *s, double mass, const double p[3], const double Ic[6], const double q[4]) {
  double I[6];
  xml_inertia_rotate(I, Ic, q);
  if (s->n++ == 0) {
    memcpy(s->c1, p, sizeof s->c1);
    memcpy(s->I1, I, sizeof s->I1);
  }
  const double d2 = ks_vec3_dot(p, p);
  s->m += mass;
  ks_vec3_addscl(s->mc, p, mass);
  s->I[0] += I[0] + mass * (d2 - p[0] * p[0]);
  s->I[1] += I[1] + mass * (d2 - p[1] * p[1]);
  s->I[2] += I[2] + mass * (d2 - p[2] * p[2]);
  s->I[3] += I[3] - mass * p[0] * p[1];
  s->I[4] += I[4] - mass * p[0] * p[2];
  s->I[5] += I[5] - mass * p[1] * p[2];
}

/* The mass centre and the inertia about it of the sum. */
static void mass_centre(const mass_sum *s, double com[3], double I[6]) {
  if (s->n == 1) {
    memcpy(com, s->c1, sizeof s->c1);
    memcpy(I, s->I1, sizeof s->I1);
    return;
  }
  ks_vec3_scale(com, s->mc, 1 / s->m);
  const double d2 = ks_vec3_dot(com, com), m = s->m;
  I[0] = s->I[0] - m * (d2 - com[0] * com[0]);
  I[1] = s->I[1] - m * (d2 - com[1] * com[1]);
  I[2] = s->I[2] - m * (d2 - com[2] * com[2]);
  I[3] = s->I[3] + m * com[0] * com[1];
  I[4] = s->I[4] + m * com[0] * com[2];
  I[5] = s->I[5] + m * com[1] * com[2];
}

/* A body's <inertial>: mass, centre and inertia (in body axes) into *s. */
static int read_inertial(mjcf *m, xml_node *in, mass_sum *s) {
  xml_ctx *c = m->c;
  xml_pose p;
  double mass, Ic[6] = {0};
  int rc, present, pd, pf;
  if ((rc = read_pose(m, in, &p))) return rc;
  if ((rc = xml_number(c, in, "mass", &mass, &present))) return rc;
  if (!present) return xml_fail(c, in, "required attribute 'mass' is missing");
  if (!(mass > 0)) return xml_fail(c, in, "mass must be positive (kanesim bodies need mass > 0), got %.17g", mass);
  if ((rc = xml_numbers(c, in, "diaginertia", Ic, 3, 3, NULL, &pd))) return rc;
  if ((rc = xml_numbers(c, in, "fullinertia", Ic, 6, 6, NULL, &pf))) return rc;
  if (pd && pf) return xml_fail(c, in, "attributes diaginertia and fullinertia: use one");
  if (!pd && !pf) return xml_fail(c, in, "an <inertial> needs diaginertia or fullinertia");
  if ((rc = xml_check_inertia(c, in, "inertial", Ic))) return rc;
  mass_add(s, mass, p.p, Ic, p.q);
  return KS_OK;
}

/* A geom's mass properties into *s (only geoms of a body whose inertia comes from its geoms). */
static int add_geom(mjcf *m, xml_node *g, mass_sum *s) {
  xml_ctx *c = m->c;
  const char *type = xml_get(g, "type");
  if (!type) type = "sphere";
  double size[3] = {0, 0, 0}, ft[6], density = MJCF_DENSITY, mass = 0;
  int nsize = 0, has_ft, has_mass, rc;
  xml_pose p;
  if ((rc = xml_numbers(c, g, "size", size, 1, 3, &nsize, NULL))) return rc;
  if ((rc = xml_numbers(c, g, "fromto", ft, 6, 6, NULL, &has_ft))) return rc;
  if ((rc = xml_number(c, g, "density", &density, NULL))) return rc;
  if ((rc = xml_number(c, g, "mass", &mass, &has_mass))) return rc;
  if (!(density >= 0)) return xml_fail(c, g, "density must not be negative, got %.17g", density);
  if (has_mass && !(mass >= 0)) return xml_fail(c, g, "mass must not be negative, got %.17g", mass);
  if ((rc = read_pose(m, g, &p))) return rc;
  int kind = !strcmp(type, "sphere") ? 0 : !strcmp(type, "capsule") ? 1 : !strcmp(type, "cylinder") ? 2
           : !strcmp(type, "box") ? 3 : !strcmp(type, "ellipsoid") ? 4 : -1;
  if (kind < 0)
    return xml_fail(c, g, "geom type '%s': kanesim derives inertia only from sphere, capsule, cylinder, box and "
                    "ellipsoid geoms; give the body an <inertial>", type);
  if (has_ft) {
    if (kind != 1 && kind != 2)
      return xml_fail(c, g, "fromto is supported on capsule and cylinder geoms only (this one is a %s)", type);
    double d[3] = {ft[3] - ft[0], ft[4] - ft[1], ft[5] - ft[2]};
    double l = ks_vec3_norm(d);
    if (!(l > 0)) return xml_fail(c, g, "attribute fromto: the two points coincide");
    ks_vec3_scale(d, d, 1 / l);
    p.p[0] = 0.5 * (ft[0] + ft[3]), p.p[1] = 0.5 * (ft[1] + ft[4]), p.p[2] = 0.5 * (ft[2] + ft[5]);
    xml_quat_z_to(p.q, d);
    size[1] = 0.5 * l;
    if (nsize < 2) nsize = 2;
  }
  static const int need[5] = {1, 2, 2, 3, 3};
  if (nsize < need[kind])
    return xml_fail(c, g, "a %s geom needs %d size number%s, got %d", type, need[kind], need[kind] > 1 ? "s" : "", nsize);
  for (int i = 0; i < need[kind]; i++)
    if (!(size[i] > 0)) return xml_fail(c, g, "size must be positive, got %.17g", size[i]);
  const double r = size[0], h = size[1];
  double V, Ic[6] = {0};
  switch (kind) {
    case 0: V = 4.0 / 3 * KS_PI * r * r * r; break;
    case 1: V = KS_PI * r * r * 2 * h + 4.0 / 3 * KS_PI * r * r * r; break;
    case 2: V = KS_PI * r * r * 2 * h; break;
    case 3: V = 8 * size[0] * size[1] * size[2]; break;
    default: V = 4.0 / 3 * KS_PI * size[0] * size[1] * size[2]; break;
  }
  if (!has_mass) mass = density * V;
  if (!(mass > 0)) return KS_OK; /* adds nothing */
  const double rho = mass / V;
  switch (kind) {
    case 0: Ic[0] = Ic[1] = Ic[2] = 0.4 * mass * r * r; break;
    case 1: { /* a cylinder and two hemispheres, as MuJoCo */
      double mc = rho * KS_PI * r * r * 2 * h, ms = rho * 4.0 / 3 * KS_PI * r * r * r, H = 2 * h;
      Ic[0] = Ic[1] = mc * (3 * r * r + H * H) / 12 + ms * (0.4 * r * r + 0.375 * r * H + 0.25 * H * H);
      Ic[2] = 0.5 * mc * r * r + 0.4 * ms * r * r;
      break;
    }
    case 2: Ic[0] = Ic[1] = mass * (3 * r * r + 4 * h * h) / 12, Ic[2] = 0.5 * mass * r * r; break;
    case 3: {
      const double x2 = size[0] * size[0], y2 = size[1] * size[1], z2 = size[2] * size[2];
      Ic[0] = mass / 3 * (y2 + z2), Ic[1] = mass / 3 * (x2 + z2), Ic[2] = mass / 3 * (x2 + y2);
      break;
    }
    default: {
      const double x2 = size[0] * size[0], y2 = size[1] * size[1], z2 = size[2] * size[2];
      Ic[0] = mass / 5 * (y2 + z2), Ic[1] = mass / 5 * (x2 + z2), Ic[2] = mass / 5 * (x2 + y2);
      break;
    }
  }
  mass_add(s, mass, p.p, Ic, p.q);
  return KS_OK;
}

/* ---------------------------------------------------------------------------
 * Bodies and joints.
 * ------------------------------------------------------------------------- */

/* Point p and rotation q in body b's frame (b = -1: world) as a frame on the scene body. */
static void frame_on(const mjcf *m, int b, const xml_pose *f, double pos[3], double rot[4]) {
  memcpy(pos, f->p, 3 * sizeof *pos);
  if (b >= 0) ks_vec3_sub(pos, pos, m->bodies[b].com);
  memcpy(rot, f->q, 4 * sizeof *rot);
  xml_quat_unit(rot);
}

/* A body's name: its name attribute or body_<id>. */
static const char *body_name(xml_node *n, int id, char buf[32]) {
  const char *nm = xml_get(n, "name");
  if (nm) return nm;
  snprintf(buf, 32, "body_%d", id);
  return buf;
}

/* Why an element of an MJCF model is not read (the warning's tail). */
static const char *mjcf_hint(const xml_node *n) {
  static const struct {
    const char *name, *why;
  } hints[] = {{"geom", "kanesim has no contact (and this geom's mass is not used)"},
               {"site", "not part of the dynamics"},
               {"camera", "not part of the dynamics"},
               {"light", "not part of the dynamics"},
               {"asset", "not part of the dynamics"},
               {"visual", "not part of the dynamics"},
               {"statistic", "not part of the dynamics"},
               {"size", "not part of the dynamics"},
               {"actuator", "no actuators in kanesim (a drive or joint_torque in the JSON scene instead)"},
               {"sensor", "no sensors in kanesim"},
               {"tendon", "no tendons in kanesim"},
               {"contact", "kanesim has no contact"},
               {"flag", "no simulation flags in kanesim"}};
  for (size_t i = 0; i < sizeof hints / sizeof hints[0]; i++)
    if (!strcmp(n->name, hints[i].name)) return hints[i].why;
  return NULL;
}

/* The joint elements of body b (at most MJ_MAXJ): their kinds, elements and count. */
static int body_joints(mjcf *m, mj_body *b, xml_node *jn[MJ_MAXJ], int kind[MJ_MAXJ], int *nj) {
  xml_ctx *c = m->c;
  *nj = 0;
  for (xml_node *k = b->node->first; k; k = k->next) {
    int is_joint = !strcmp(k->name, "joint"), is_free = !strcmp(k->name, "freejoint");
    if (!is_joint && !is_free) continue;
    k->known = 1;
    if (*nj == MJ_MAXJ)
      return xml_fail(c, k, "a fourth joint in one body (the first at line %d): kanesim maps at most three "
                      "(slide, slide, hinge: planar)", jn[0]->line);
    int t = MJ_FREE;
    if (is_joint) {
      const char *ty = xml_get(k, "type");
      if (!ty || !strcmp(ty, "hinge")) t = MJ_HINGE;
      else if (!strcmp(ty, "slide")) t = MJ_SLIDE;
      else if (!strcmp(ty, "ball")) t = MJ_BALL;
      else if (!strcmp(ty, "free")) t = MJ_FREE;
      else return xml_fail(c, k, "unknown joint type '%s' (known: hinge, slide, ball, free)", ty);
    }
    jn[*nj] = k;
    kind[(*nj)++] = t;
  }
  return KS_OK;
}

/* A joint element's pos and unit axis (default 0 0 1) in the body frame. */
static int joint_pos_axis(mjcf *m, xml_node *jn, double pos[3], double axis[3]) {
  int rc;
  pos[0] = pos[1] = pos[2] = 0;
  axis[0] = axis[1] = 0, axis[2] = 1;
  if ((rc = xml_numbers(m->c, jn, "pos", pos, 3, 3, NULL, NULL))) return rc;
  if ((rc = xml_numbers(m->c, jn, "axis", axis, 3, 3, NULL, NULL))) return rc;
  double l = ks_vec3_norm(axis);
  if (!(l > 1e-12)) return xml_fail(m->c, jn, "the axis must not be zero");
  ks_vec3_scale(axis, axis, 1 / l);
  return KS_OK;
}

/* Rotation of the frame with axes x, z (unit, perpendicular; y = z x x) into q. */
static void quat_xz(double q[4], const double x[3], const double z[3]) {
  double y[3], R[9];
  ks_vec3_cross(y, z, x);
  for (int i = 0; i < 3; i++) R[3 * i] = x[i], R[3 * i + 1] = y[i], R[3 * i + 2] = z[i];
  ks_mat_to_quat(q, R);
  xml_quat_unit(q);
}

/* Several hinge and slide joints of one body (MuJoCo composes them in
 * document order) as one scene joint: two perpendicular hinges at one point
 * -> universal, a slide and a hinge along one axis -> cylindrical, slide,
 * slide, hinge with the hinge along the slides' cross product -> planar.
 * Sets b's joint fields, *kind and the joint frame *jp in the body frame. */
static int compose_joints(mjcf *m, mj_body *b, const char *name, xml_node *jn[], const int kinds[], int nj,
                          int *kind, xml_pose *jp) {
  double pos[MJ_MAXJ][3];
  int rc, ok = 0;
  for (int i = 0; i < nj; i++)
    if (kinds[i] == MJ_HINGE || kinds[i] == MJ_SLIDE) {
      if ((rc = joint_pos_axis(m, jn[i], pos[i], b->jaxis[i]))) return rc;
      b->jkind[i] = kinds[i];
      b->jq[i] = i;
    }
  b->nj = nj;
  double (*a)[3] = b->jaxis, t[3];
  *jp = xml_pose_identity();
  if (nj == 2 && kinds[0] == MJ_HINGE && kinds[1] == MJ_HINGE) {
    ks_vec3_sub(t, pos[1], pos[0]);
    ok = ks_vec3_norm(t) <= 1e-12 * (1 + ks_vec3_norm(pos[0])) && fabs(ks_vec3_dot(a[0], a[1])) <= MJ_AXIS_TOL;
    *kind = MJ_UNIVERSAL; /* z along the first axis, x along the second */
    memcpy(jp->p, pos[0], sizeof jp->p);
    quat_xz(jp->q, a[1], a[0]);
  } else if (nj == 2 && kinds[0] != kinds[1] && kinds[0] != MJ_BALL && kinds[0] != MJ_FREE && kinds[1] != MJ_BALL &&
             kinds[1] != MJ_FREE) {
    int h = kinds[0] == MJ_HINGE ? 0 : 1;
    ok = ks_vec3_dot(a[0], a[1]) >= 1 - MJ_AXIS_TOL;
    *kind = MJ_CYLINDRICAL; /* q = [d, theta]: the slide's coordinate first */
    b->jq[h] = 1, b->jq[1 - h] = 0;
    memcpy(jp->p, pos[h], sizeof jp->p);
    xml_quat_z_to(jp->q, a[h]);
  } else if (nj == 3 && kinds[0] == MJ_SLIDE && kinds[1] == MJ_SLIDE && kinds[2] == MJ_HINGE) {
    ks_vec3_cross(t, a[0], a[1]);
    ok = fabs(ks_vec3_dot(a[0], a[1])) <= MJ_AXIS_TOL && ks_vec3_dot(t, a[2]) >= 1 - MJ_AXIS_TOL;
    *kind = MJ_PLANAR; /* x, y along the slides, z along the hinge */
    memcpy(jp->p, pos[2], sizeof jp->p);
    quat_xz(jp->q, a[0], a[2]);
  }
  if (ok) return KS_OK;
  static const char *const kname[] = {"none", "hinge", "slide", "ball", "free"};
  char list[200] = "";
  size_t len = 0;
  for (int i = 0; i < nj && len < sizeof list; i++) {
    int w = snprintf(list + len, sizeof list - len, "%s%s (line %d)", i ? ", " : "", kname[kinds[i]], jn[i]->line);
    if (w > 0) len += (size_t)w;
  }
  return xml_fail(m->c, b->node, "body '%s' has the joints %s: kanesim imports several joints in one body only as "
                  "two perpendicular hinges at one point (universal), a slide and a hinge along the same axis "
                  "(cylindrical), or slide, slide, hinge with perpendicular slides and the hinge along their cross "
                  "product (planar)", name, list);
}

/* Body b (parent already done): its pose, mass properties, scene body and joint. */
static int add_body(mjcf *m, int bi) {
  xml_ctx *c = m->c;
  ks_scene *s = c->s;
  mj_body *b = &m->bodies[bi];
  xml_node *n = b->node;
  int rc;
  if ((rc = read_pose(m, n, &b->local))) return rc;
  xml_pose pw = b->parent >= 0 ? m->bodies[b->parent].world : xml_pose_identity();
  b->world = xml_pose_mul(&pw, &b->local);

  /* mass properties */
  mass_sum ms;
  memset(&ms, 0, sizeof ms);
  xml_node *in = xml_child(n, "inertial");
  int use_geoms = m->fromgeom == 1 || (m->fromgeom == 2 && !in);
  if (in && !use_geoms && (rc = read_inertial(m, in, &ms))) return rc;
  if (in && use_geoms) {
    xml_ignore(in);
    if ((rc = xml_warn(c, in, "<inertial> ignored: <compiler inertiafromgeom=\"true\"> takes the mass from the geoms")))
      return rc;
  }
  for (xml_node *g = n->first; g; g = g->next) {
    if (strcmp(g->name, "geom")) continue;
    g->known = 1;
    if (use_geoms) {
      if ((rc = add_geom(m, g, &ms))) return rc;
    } else {
      xml_ignore(g);
      if ((rc = xml_warn(c, g, "<geom> ignored: kanesim has no contact, and the body's <inertial> gives its mass")))
        return rc;
    }
  }
  char buf[32];
  const char *name = body_name(n, bi + 1, buf);
  if (!(ms.m > 0))
    return xml_fail(c, n, "body '%s' has no mass (%s): kanesim bodies need mass > 0", name,
                    use_geoms ? "no <inertial>, and its geoms give none" : "its <inertial> gives none");
  double I[6];
  mass_centre(&ms, b->com, I);
  if ((rc = xml_check_inertia(c, n, use_geoms ? "inertia of the body's geoms" : "body", I))) return rc;
  int k = xml_add_body(c, n, name);
  if (k < 0) return k;
  ks_scene_body *sb = &s->bodies[k];
  sb->mass = ms.m;
  memcpy(sb->inertia, I, sizeof I);
  ks_quat_rotate(sb->position, b->world.q, b->com);
  ks_vec3_add(sb->position, sb->position, b->world.p);
  memcpy(sb->rotation, b->world.q, sizeof sb->rotation);
  xml_quat_unit(sb->rotation);
  sb->has_position = sb->has_rotation = 1;

  /* its joint */
  xml_node *jns[MJ_MAXJ];
  int kinds[MJ_MAXJ], nj, kind = MJ_NONE;
  xml_pose comp = xml_pose_identity();
  if ((rc = body_joints(m, b, jns, kinds, &nj))) return rc;
  xml_node *jn = nj ? jns[0] : NULL;
  if (nj == 1) kind = kinds[0];
  if (nj > 1 && (rc = compose_joints(m, b, name, jns, kinds, nj, &kind, &comp))) return rc;
  b->jtype = kind;
  static const ks_joint_type types[] = {KS_JOINT_FIXED,     KS_JOINT_REVOLUTE,  KS_JOINT_PRISMATIC,
                                        KS_JOINT_SPHERICAL, KS_JOINT_FREE,      KS_JOINT_UNIVERSAL,
                                        KS_JOINT_CYLINDRICAL, KS_JOINT_PLANAR};
  char jname[600];
  int named = 0;
  for (int i = 0; i < nj; i++) named |= xml_get(jns[i], "name") != NULL;
  if (!named) {
    snprintf(jname, sizeof jname, "%s_%s", name, jn ? "joint0" : "weld");
  } else { /* the joints' names joined with '+', an unnamed one as BODY_jointK */
    size_t len = 0;
    for (int i = 0; i < nj && len < sizeof jname; i++) {
      const char *g = xml_get(jns[i], "name");
      int w = g ? snprintf(jname + len, sizeof jname - len, "%s%s", i ? "+" : "", g)
                : snprintf(jname + len, sizeof jname - len, "%s%s_joint%d", i ? "+" : "", name, i);
      if (w > 0) len += (size_t)w;
    }
  }
  int j = xml_add_joint(c, jn ? jn : n, jname, types[kind]);
  if (j < 0) return j;
  b->joint = j;
  ks_scene_joint *sj = &s->joints[j];
  sj->parent = b->parent; /* scene body indices are the MJCF body indices */
  sj->child = k;
  xml_pose fp = b->local, fc = xml_pose_identity();
  if (kind == MJ_FREE) {
    if (b->parent >= 0)
      return xml_fail(c, jn, "a free joint must be on a body of <worldbody> (this body's parent is '%s')",
                      s->bodies[b->parent].name);
    fp = xml_pose_identity();
    memcpy(sj->q0, b->world.p, 3 * sizeof *sj->q0); /* qpos0: the body's pose */
    memcpy(sj->q0 + 3, b->world.q, 4 * sizeof *sj->q0);
    xml_quat_unit(sj->q0 + 3);
    sj->has_q0 = 1;
  } else if (nj > 1) {
    fp = xml_pose_mul(&fp, &comp);
    fc = comp;
  } else if (kind != MJ_NONE) {
    xml_pose jp = xml_pose_identity();
    double axis[3] = {0, 0, 1};
    if ((rc = xml_numbers(c, jn, "pos", jp.p, 3, 3, NULL, NULL))) return rc;
    if (kind != MJ_BALL) {
      if ((rc = xml_numbers(c, jn, "axis", axis, 3, 3, NULL, NULL))) return rc;
      double l = ks_vec3_norm(axis);
      if (!(l > 1e-12)) return xml_fail(c, jn, "the axis must not be zero");
      ks_vec3_scale(axis, axis, 1 / l);
      xml_quat_z_to(jp.q, axis);
      b->nj = 1;
      b->jkind[0] = kind;
      b->jq[0] = 0;
      memcpy(b->jaxis[0], axis, sizeof axis);
    } else {
      xml_get(jn, "axis"); /* a ball joint has no axis */
    }
    fp = xml_pose_mul(&fp, &jp);
    fc = jp;
  }
  frame_on(m, b->parent, &fp, sj->parent_pos, sj->parent_rot);
  frame_on(m, bi, &fc, sj->child_pos, sj->child_rot);
  return KS_OK;
}

/* Every <body> below <worldbody>, in document order, parents first (no recursion). */
static int add_bodies(mjcf *m, xml_node *wb) {
  xml_ctx *c = m->c;
  int nb = 0, rc;
  for (xml_node *n = wb->first; n; n = xml_next(n, wb, !strcmp(n->name, "body"))) nb += !strcmp(n->name, "body");
  if (!nb) return xml_fail(c, wb, "no <body>: a scene needs at least one body");
  m->bodies = calloc((size_t)nb, sizeof *m->bodies);
  m->by_name = calloc((size_t)nb, sizeof *m->by_name);
  if (!m->bodies || !m->by_name) return xml_fail_memory(c);
  for (xml_node *n = wb->first; n; n = xml_next(n, wb, !strcmp(n->name, "body"))) {
    if (strcmp(n->name, "body")) continue;
    n->known = 1;
    int bi = m->nbody++;
    n->user = bi;
    mj_body *b = &m->bodies[bi];
    b->node = n;
    b->parent = n->parent == wb ? -1 : n->parent->user;
    if ((rc = add_body(m, bi))) return rc;
    m->by_name[bi] = (xml_name){c->s->bodies[bi].name, bi};
  }
  return KS_OK;
}

/* ---------------------------------------------------------------------------
 * Default classes (MuJoCo's <default>): a nested <default class="NAME">
 * inherits every attribute of its parent class and overrides some; the
 * class of an element is its class attribute, else the childclass of its
 * nearest ancestor body that has one, else the top-level class. Only the
 * attributes the importer reads are taken from a class (copied onto the
 * element when it does not give them itself); the others stay on the
 * class's element and are warned about there.
 * ------------------------------------------------------------------------- */

/* The elements a class gives defaults to, and the attributes read of each
 * (a geom's orientation, one of orientation_keys, is taken as one value). */
enum { DK_JOINT, DK_GEOM, DK_EQUALITY, DK_N };
static const char *const dk_element[DK_N] = {"joint", "geom", "equality"};
static const char *const dk_attrs[DK_N][7] = {{"type", "pos", "axis", NULL},
                                              {"type", "size", "fromto", "density", "mass", "pos", NULL},
                                              {"active", NULL}};

/* A default class. */
typedef struct mj_class {
  const char *name;
  xml_node *node;           /* its <default> */
  int parent;               /* index of the parent class, -1: the top-level class */
  xml_node *elem[DK_N];     /* its <joint>, <geom>, <equality> (NULL: none) */
} mj_class;

/* The value of attribute name of n without marking it read; NULL if absent. */
static const char *attr_of(const xml_node *n, const char *name) {
  for (int i = 0; i < n->nattr; i++)
    if (!strcmp(n->attr[i].name, name)) return n->attr[i].value;
  return NULL;
}

/* The orientation attribute n gives (index into orientation_keys), -1 none. */
static int orientation_of(const xml_node *n) {
  for (int k = 0; k < 5; k++)
    if (attr_of(n, orientation_keys[k])) return k;
  return -1;
}

/* One class's <default> element d (its parent class already read). */
static int read_class(mjcf *m, xml_node *d, int parent) {
  xml_ctx *c = m->c;
  int ci = m->nclass++;
  mj_class *k = &m->classes[ci];
  d->known = 1;
  d->user = ci;
  k->node = d;
  k->parent = parent;
  k->name = xml_get(d, "class");
  if (!k->name) {
    if (parent >= 0) return xml_fail(c, d, "a nested <default> needs a class attribute");
    k->name = "main";
  }
  for (xml_node *e = d->first; e; e = e->next)
    for (int t = 0; t < DK_N; t++) {
      if (strcmp(e->name, dk_element[t])) continue;
      if (k->elem[t])
        return xml_fail(c, e, "a second <%s> in default class '%s' (the first at line %d)", e->name, k->name,
                        k->elem[t]->line);
      k->elem[t] = e;
      e->known = 1;
      for (int a = 0; dk_attrs[t][a]; a++) xml_get(e, dk_attrs[t][a]);
      if (t == DK_GEOM) {
        int first = orientation_of(e);
        for (int o = 0; o < 5; o++)
          if (xml_get(e, orientation_keys[o]) && o != first)
            return xml_fail(c, e, "attributes %s and %s both give the orientation: use one", orientation_keys[first],
                            orientation_keys[o]);
      }
    }
  return KS_OK;
}

/* The <default> tree below <mujoco> (at most one top-level <default>): every class, parents first. */
static int read_defaults(mjcf *m, xml_node *root) {
  xml_ctx *c = m->c;
  xml_node *top = NULL;
  for (xml_node *n = root->first; n; n = n->next)
    if (!strcmp(n->name, "default")) {
      if (top) return xml_fail(c, n, "a second top-level <default> (the first at line %d): nest the classes in one", top->line);
      top = n;
    }
  if (!top) return KS_OK;
  int count = 0, rc;
  for (xml_node *n = top; n; n = xml_next(n, top, !strcmp(n->name, "default"))) count += !strcmp(n->name, "default");
  m->classes = calloc((size_t)count, sizeof *m->classes);
  m->class_by_name = calloc((size_t)count, sizeof *m->class_by_name);
  if (!m->classes || !m->class_by_name) return xml_fail_memory(c);
  for (xml_node *n = top; n; n = xml_next(n, top, !strcmp(n->name, "default"))) {
    if (strcmp(n->name, "default")) continue;
    if ((rc = read_class(m, n, n == top ? -1 : n->parent->user))) return rc;
    m->class_by_name[m->nclass - 1] = (xml_name){m->classes[m->nclass - 1].name, m->nclass - 1};
  }
  xml_names_sort(m->class_by_name, m->nclass);
  for (int i = 1; i < m->nclass; i++)
    if (!strcmp(m->class_by_name[i].name, m->class_by_name[i - 1].name)) {
      const mj_class *k = &m->classes[m->class_by_name[i].index];
      return xml_fail(c, k->node, "default class '%s' is defined twice (first at line %d)", k->name,
                      m->classes[m->class_by_name[i - 1].index].node->line);
    }
  return KS_OK;
}

/* The class named by attribute attr of n (class or childclass) into *ci;
 * absent: *ci unchanged. */
static int class_attr(mjcf *m, xml_node *n, const char *attr, int *ci) {
  const char *nm = xml_get(n, attr);
  if (!nm) return KS_OK;
  int k = m->nclass ? xml_names_find(m->class_by_name, m->nclass, nm) : -1;
  if (k < 0) return xml_fail(m->c, n, "attribute %s: unknown default class '%s'", attr, nm);
  *ci = k;
  return KS_OK;
}

/* Element n of kind t takes the attributes it does not give from class ci
 * (-1: none) and the classes above it, the nearest first. */
static int apply_class(mjcf *m, xml_node *n, int t, int ci) {
  for (int a = 0; dk_attrs[t][a]; a++) {
    const char *name = dk_attrs[t][a];
    if (attr_of(n, name)) continue;
    for (int k = ci; k >= 0; k = m->classes[k].parent) {
      const xml_node *e = m->classes[k].elem[t];
      const char *v = e ? attr_of(e, name) : NULL;
      if (!v) continue;
      if (xml_attr_add(m->doc, n, name, v)) return xml_fail_memory(m->c);
      break;
    }
  }
  if (t != DK_GEOM || orientation_of(n) >= 0) return KS_OK;
  for (int k = ci; k >= 0; k = m->classes[k].parent) {
    const xml_node *e = m->classes[k].elem[t];
    int o = e ? orientation_of(e) : -1;
    if (o < 0) continue;
    if (xml_attr_add(m->doc, n, orientation_keys[o], attr_of(e, orientation_keys[o]))) return xml_fail_memory(m->c);
    break;
  }
  return KS_OK;
}

/* The classes applied to the joints and geoms of <worldbody> and the
 * elements of <equality> (each element's user field holds the class its
 * children take, a body's childclass or its parent's, until add_bodies
 * numbers the bodies). */
static int apply_defaults(mjcf *m, xml_node *root, xml_node *wb) {
  int rc, top = m->nclass ? 0 : -1;
  wb->user = top;
  for (xml_node *n = wb->first; n; n = xml_next(n, wb, 1)) {
    int ci = n->parent->user;
    if (!strcmp(n->name, "body") && (rc = class_attr(m, n, "childclass", &ci))) return rc;
    n->user = ci; /* what the elements below take */
    int t = !strcmp(n->name, "joint") ? DK_JOINT : !strcmp(n->name, "geom") ? DK_GEOM : -1;
    if (t < 0) continue;
    if ((rc = class_attr(m, n, "class", &ci)) || (rc = apply_class(m, n, t, ci))) return rc;
  }
  for (xml_node *n = root->first; n; n = n->next) {
    if (strcmp(n->name, "equality")) continue;
    for (xml_node *e = n->first; e; e = e->next) {
      if (strcmp(e->name, "connect") && strcmp(e->name, "weld")) continue;
      int ci = top;
      if ((rc = class_attr(m, e, "class", &ci)) || (rc = apply_class(m, e, DK_EQUALITY, ci))) return rc;
    }
  }
  return KS_OK;
}

/* ---------------------------------------------------------------------------
 * Keyframe, equality, options.
 * ------------------------------------------------------------------------- */

/* A body attribute of an equality: index, -1 for world; absent: dflt (-2: required). */
static int equality_body(mjcf *m, xml_node *e, const char *attr, int dflt, int *out) {
  const char *nm = xml_get(e, attr);
  if (!nm) {
    if (dflt == -2)
      return xml_fail(m->c, e, "required attribute '%s' is missing (site-based equalities are not supported)", attr);
    *out = dflt;
    return KS_OK;
  }
  if (!strcmp(nm, "world")) {
    *out = -1;
    return KS_OK;
  }
  *out = xml_names_find(m->by_name, m->nbody, nm);
  if (*out < 0) return xml_fail(m->c, e, "attribute %s: unknown body '%s'", attr, nm);
  return KS_OK;
}

/* Orientations and angular velocities of the bodies in the initial state
 * (the key's qpos / qvel, else the reference configuration at rest), for the
 * initial coordinates of the spherical loop closures. */
static void initial_rotations(mjcf *m) {
  const ks_scene *s = m->c->s;
  for (int i = 0; i < m->nbody; i++) {
    mj_body *b = &m->bodies[i];
    const ks_scene_joint *j = &s->joints[b->joint];
    double qp[4] = {1, 0, 0, 0}, wp[3] = {0, 0, 0}, t[4], R[9], d[3];
    if (b->parent >= 0) {
      memcpy(qp, m->bodies[b->parent].q, sizeof qp);
      memcpy(wp, m->bodies[b->parent].w, sizeof wp);
    }
    ks_quat_mul(b->q, qp, b->local.q);
    memcpy(b->w, wp, sizeof wp);
    switch (b->jtype) {
      case MJ_HINGE:
      case MJ_UNIVERSAL:
      case MJ_CYLINDRICAL:
      case MJ_PLANAR: /* the hinges, in MuJoCo's order */
        for (int k = 0; k < b->nj; k++) {
          if (b->jkind[k] != MJ_HINGE) continue;
          ks_quat_from_axis_angle(t, b->jaxis[k], j->q0[b->jq[k]]);
          ks_quat_mul(qp, b->q, t);
          memcpy(b->q, qp, sizeof qp);
          ks_quat_rotate(d, b->q, b->jaxis[k]);
          ks_vec3_addscl(b->w, d, j->u0[b->jq[k]]);
        }
        break;
      case MJ_BALL:
      case MJ_FREE:
        if (b->jtype == MJ_BALL) {
          ks_quat_mul(qp, b->q, j->q0);
          memcpy(b->q, qp, sizeof qp);
        } else {
          memcpy(b->q, j->q0 + 3, sizeof b->q);
          memset(b->w, 0, sizeof b->w);
        }
        ks_quat_to_mat(R, b->q);
        ks_mat3_mulvec(d, R, b->jtype == MJ_BALL ? j->u0 : j->u0 + 3);
        ks_vec3_add(b->w, b->w, d);
        break;
      default: break;
    }
    ks_quat_normalize(b->q);
  }
}

/* An <equality><connect> (weld = 0) or <weld> (1): a spherical or fixed loop-closure joint. */
static int add_equality(mjcf *m, xml_node *e, int index, int weld) {
  xml_ctx *c = m->c;
  int b1 = -1, b2 = -1, rc;
  if ((rc = equality_body(m, e, "body1", -2, &b1)) || (rc = equality_body(m, e, "body2", -1, &b2))) return rc;
  if (b1 == b2) return xml_fail(c, e, "body1 and body2 are the same body");
  const char *active = xml_get(e, "active");
  if (active && (!strcmp(active, "false") || !strcmp(active, "0")))
    return xml_warn(c, e, "inactive <%s> (active=\"%s\") ignored", e->name, active);
  double anchor[3] = {0, 0, 0}, rel[7] = {0, 1, 0, 0, 0, 0, 0};
  int has_anchor, has_rel = 0;
  if ((rc = xml_numbers(c, e, "anchor", anchor, 3, 3, NULL, &has_anchor))) return rc;
  if (!weld && !has_anchor) return xml_fail(c, e, "required attribute 'anchor' is missing");
  if (weld && (rc = xml_numbers(c, e, "relpose", rel, 7, 7, NULL, &has_rel))) return rc;
  char name[64];
  const char *given = xml_get(e, "name");
  if (!given) snprintf(name, sizeof name, "%s_%d", weld ? "weld" : "connect", index);
  int j = xml_add_joint(c, e, given ? given : name, weld ? KS_JOINT_FIXED : KS_JOINT_SPHERICAL);
  if (j < 0) return j;
  ks_scene_joint *sj = &c->s->joints[j];
  sj->parent = b1;
  sj->child = b2;
  xml_pose w1 = b1 >= 0 ? m->bodies[b1].world : xml_pose_identity();
  xml_pose w2 = b2 >= 0 ? m->bodies[b2].world : xml_pose_identity();
  xml_pose f1 = xml_pose_identity(), f2 = xml_pose_identity();
  if (!weld) { /* the anchor on body1; on body2 the same world point in the reference configuration */
    memcpy(f1.p, anchor, sizeof anchor);
    xml_pose aw = xml_pose_mul(&w1, &f1);
    f2 = xml_pose_between(&w2, &aw);
  } else { /* the anchor on body2; on body1 the same frame, through relpose or the reference configuration */
    memcpy(f2.p, anchor, sizeof anchor);
    xml_pose t12;
    if (has_rel && (rel[3] != 0 || rel[4] != 0 || rel[5] != 0 || rel[6] != 0)) {
      memcpy(t12.p, rel, 3 * sizeof *rel);
      memcpy(t12.q, rel + 3, 4 * sizeof *rel);
      xml_quat_unit(t12.q);
    } else {
      t12 = xml_pose_between(&w1, &w2);
    }
    f1 = xml_pose_mul(&t12, &f2);
  }
  frame_on(m, b1, &f1, sj->parent_pos, sj->parent_rot);
  frame_on(m, b2, &f2, sj->child_pos, sj->child_rot);
  if (!weld) { /* q0, u0 from the initial state: kanesim may make a spherical closure a tree joint */
    double q1[4] = {1, 0, 0, 0}, q2[4] = {1, 0, 0, 0}, v1[3] = {0, 0, 0}, v2[3] = {0, 0, 0}, a[4], b[4], cj[4], dw[3];
    if (b1 >= 0) memcpy(q1, m->bodies[b1].q, sizeof q1), memcpy(v1, m->bodies[b1].w, sizeof v1);
    if (b2 >= 0) memcpy(q2, m->bodies[b2].q, sizeof q2), memcpy(v2, m->bodies[b2].w, sizeof v2);
    ks_quat_mul(a, q1, sj->parent_rot); /* parent joint frame -> world */
    ks_quat_mul(b, q2, sj->child_rot);  /* child joint frame -> world */
    ks_quat_conj(cj, a);
    ks_quat_mul(sj->q0, cj, b);
    if (sj->q0[0] < 0) for (int i = 0; i < 4; i++) sj->q0[i] = -sj->q0[i];
    xml_quat_unit(sj->q0);
    ks_vec3_sub(dw, v2, v1);
    ks_quat_conj(cj, b);
    ks_quat_rotate(sj->u0, cj, dw);
    sj->has_q0 = sj->has_u0 = 1;
  }
  return KS_OK;
}

/* The first <key> of the first <keyframe>: qpos and qvel of the joints, in body order. */
static int read_key(mjcf *m, xml_node *key) {
  xml_ctx *c = m->c;
  ks_scene *s = c->s;
  static const int nq[] = {0, 1, 1, 4, 7, 2, 2, 3}, nv[] = {0, 1, 1, 3, 6, 2, 2, 3};
  int tq = 0, tv = 0, rc = KS_OK;
  for (int i = 0; i < m->nbody; i++) tq += nq[m->bodies[i].jtype], tv += nv[m->bodies[i].jtype];
  double *v = NULL;
  int n, present;
  for (int w = 0; w < 2 && !rc; w++) {
    const char *attr = w ? "qvel" : "qpos";
    if ((rc = xml_number_list(c, key, attr, &v, &n, &present))) break;
    if (!present) continue;
    if (n != (w ? tv : tq)) {
      rc = xml_fail(c, key, "attribute %s has %d numbers; the model has %d %s", attr, n, w ? tv : tq,
                    w ? "velocities (nv)" : "position coordinates (nq)");
      break;
    }
    int at = 0;
    for (int i = 0; i < m->nbody && !rc; i++) {
      const mj_body *b = &m->bodies[i];
      int len = w ? nv[b->jtype] : nq[b->jtype];
      if (!len) continue;
      ks_scene_joint *j = &s->joints[b->joint];
      double *dst = w ? j->u0 : j->q0;
      if (b->jtype == MJ_BALL || b->jtype == MJ_FREE) memcpy(dst, v + at, (size_t)len * sizeof *v);
      else for (int k = 0; k < len; k++) dst[b->jq[k]] = v[at + k]; /* MuJoCo's order to the scene joint's */
      double *qq = w ? NULL : b->jtype == MJ_BALL ? dst : b->jtype == MJ_FREE ? dst + 3 : NULL;
      if (qq && xml_quat_unit(qq))
        rc = xml_fail(c, key, "attribute qpos: the quaternion of joint '%s' (from number %d) is zero", j->name, at + 1);
      if (w) j->has_u0 = 1;
      else j->has_q0 = 1;
      at += len;
    }
    free(v);
    v = NULL;
  }
  free(v);
  return rc;
}

/* <compiler> settings (every <compiler>, in order). */
static int read_compiler(mjcf *m, xml_node *n) {
  xml_ctx *c = m->c;
  const char *v;
  if ((v = xml_get(n, "angle"))) {
    if (!strcmp(v, "degree")) m->degree = 1;
    else if (!strcmp(v, "radian")) m->degree = 0;
    else return xml_fail(c, n, "attribute angle=\"%s\": expected \"radian\" or \"degree\"", v);
  }
  if ((v = xml_get(n, "eulerseq"))) {
    if (strlen(v) != 3 || !strchr("xyzXYZ", v[0]) || !strchr("xyzXYZ", v[1]) || !strchr("xyzXYZ", v[2]))
      return xml_fail(c, n, "attribute eulerseq=\"%s\": expected three of x, y, z, X, Y, Z", v);
    memcpy(m->eulerseq, v, 4);
  }
  if ((v = xml_get(n, "inertiafromgeom"))) {
    if (!strcmp(v, "false")) m->fromgeom = 0;
    else if (!strcmp(v, "true")) m->fromgeom = 1;
    else if (!strcmp(v, "auto")) m->fromgeom = 2;
    else return xml_fail(c, n, "attribute inertiafromgeom=\"%s\": expected false, true or auto", v);
  }
  if ((v = xml_get(n, "coordinate")) && strcmp(v, "local"))
    return xml_fail(c, n, "attribute coordinate=\"%s\": only local coordinates are supported", v);
  return KS_OK;
}

/* <option gravity timestep>: gravity, and the timestep as the output interval. */
static int read_option(mjcf *m, xml_node *n) {
  ks_scene *s = m->c->s;
  double dt;
  int present;
  int rc = xml_numbers(m->c, n, "gravity", s->gravity, 3, 3, NULL, NULL);
  if (!rc) rc = xml_number(m->c, n, "timestep", &dt, &present);
  if (!rc && present) {
    if (!(dt > 0)) return xml_fail(m->c, n, "timestep must be positive, got %.17g", dt);
    s->dt_out = dt;
    s->has_dt_out = 1;
  }
  return rc;
}

/* ---------------------------------------------------------------------------
 * The import.
 * ------------------------------------------------------------------------- */

static int import(mjcf *m, xml_node *root) {
  xml_ctx *c = m->c;
  int rc;
  const char *title = xml_get(root, "model");
  if (title && (rc = xml_set_title(c, title))) return rc;
  if ((rc = xml_expand_includes(m->doc, c))) return rc;
  for (xml_node *n = root->first; n; n = n->next) {
    if (!strcmp(n->name, "compiler")) {
      n->known = 1;
      if ((rc = read_compiler(m, n))) return rc;
    }
  }
  xml_node *wb = NULL;
  for (xml_node *n = root->first; n; n = n->next)
    if (!strcmp(n->name, "worldbody")) {
      if (wb) return xml_fail(c, n, "a second <worldbody> (the first at line %d): merge them", wb->line);
      wb = n;
      n->known = 1;
    }
  if (!wb) return xml_fail(c, root, "no <worldbody>");
  if ((rc = read_defaults(m, root)) || (rc = apply_defaults(m, root, wb))) return rc;
  if ((rc = add_bodies(m, wb))) return rc;
  xml_names_sort(m->by_name, m->nbody);

  xml_node *first_key = NULL;
  for (xml_node *n = root->first; n; n = n->next) {
    if (!strcmp(n->name, "option")) {
      n->known = 1;
      if ((rc = read_option(m, n))) return rc;
    } else if (!strcmp(n->name, "keyframe")) {
      n->known = 1;
      for (xml_node *k = n->first; k; k = k->next) {
        if (strcmp(k->name, "key")) continue;
        k->known = 1;
        if (!first_key) {
          first_key = k;
          if ((rc = read_key(m, k))) return rc;
        } else {
          xml_ignore(k);
          if ((rc = xml_warn(c, k, "<key> ignored: the first key (line %d) gives the initial state", first_key->line)))
            return rc;
        }
      }
    }
  }
  initial_rotations(m);
  int neq = 0;
  for (xml_node *n = root->first; n; n = n->next) {
    if (strcmp(n->name, "equality")) continue;
    n->known = 1;
    for (xml_node *e = n->first; e; e = e->next) {
      int weld = !strcmp(e->name, "weld");
      if (weld || !strcmp(e->name, "connect")) {
        e->known = 1;
        if ((rc = add_equality(m, e, neq, weld))) return rc;
      }
      neq++; /* MuJoCo's equality ids count every kind */
    }
  }
  return xml_warn_unused(c, root, mjcf_hint);
}

/* Import an MJCF document (root <mujoco>) into c->s. */
int ks_mjcf_import(xml_doc *d, xml_ctx *c) {
  mjcf m = {c, 1, "xyz", 2, NULL, 0, NULL, d, NULL, 0, NULL};
  c->s->gravity[2] = -MJCF_GRAVITY;
  int rc = import(&m, xml_root(d));
  free(m.bodies);
  free(m.by_name);
  free(m.classes);
  free(m.class_by_name);
  return rc;
}
