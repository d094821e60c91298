/* URDF import (apps/scenes/FORMAT.md, "URDF and MJCF models"): links with
 * inertials become bodies (body axes = link axes, origin moved to the mass
 * centre, the inertia rotated from the inertial frame into link axes), URDF
 * joints become joints whose frames have z along the URDF axis, a root link
 * named `world` is the ground and other roots float on a free joint (or are
 * fixed by <kanesim:root type="fixed">). Massless links hung on fixed joints
 * are merged into the link they hang from. The kanesim: extension elements
 * add loop closures, initial state, gravity and the run's length. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/spatial.h"
#include "scene/xml_model.h"

#define URDF_GRAVITY 9.81 /* m/s^2 along -z, the ROS convention */
#define QUAT_TOL 1e-6     /* as the JSON loader's unit-length tolerance */

/* A <link>. */
typedef struct {
  const char *name;
  xml_node *node;
  int massive;         /* has an inertial with mass > 0 */
  double mass, com[3], inertia[6]; /* com and inertia in link axes */
  int parent_joint;    /* URDF joint whose child it is, -1: a root */
  int body;            /* kanesim body, -1: none (world, or merged) */
  int owner;           /* kanesim body carrying the link, -1: the ground */
  int owner_link;      /* the link that is that body, -1: the ground */
  xml_pose in_owner;   /* link frame in the owner's link frame (ground: world) */
  xml_pose world;      /* link frame in world at q = 0 */
  int state;           /* topological walk: 0 new, 1 on the path, 2 placed */
} urdf_link;

/* A <joint> or <kanesim:loop_joint>. */
typedef struct {
  const char *name;
  xml_node *node;
  ks_joint_type type;
  int parent, child;    /* link indices */
  xml_pose origin;      /* joint frame in the parent link (URDF joints) */
  xml_pose child_origin; /* joint frame in the child link (loop joints; identity for URDF joints) */
  double axis[3];
  double length;        /* distance loop joints: the length, when has_length */
  int has_length;
  int merged;           /* a fixed joint to a massless link: no kanesim joint */
} urdf_joint;

/* The import's state. */
typedef struct {
  xml_ctx *c;
  urdf_link *links;
  int nlink;
  urdf_joint *joints;
  int njoint;
  xml_name *by_name;    /* (nlink) link names, sorted */
} urdf;

/* ---------------------------------------------------------------------------
 * Elements.
 * ------------------------------------------------------------------------- */

/* A required string attribute. */
static int need_attr(xml_ctx *c, xml_node *n, const char *attr, const char **out) {
  *out = xml_get(n, attr);
  if (!*out) return xml_fail(c, n, "required attribute '%s' is missing", attr);
  return KS_OK;
}

/* The <origin xyz rpy> child named name of n (absent: identity). */
static int read_origin(xml_ctx *c, xml_node *n, const char *name, xml_pose *out) {
  *out = xml_pose_identity();
  xml_node *o = xml_child(n, name);
  if (!o) return KS_OK;
  double rpy[3] = {0, 0, 0};
  int rc = xml_numbers(c, o, "xyz", out->p, 3, 3, NULL, NULL);
  if (!rc) rc = xml_numbers(c, o, "rpy", rpy, 3, 3, NULL, NULL);
  if (!rc) xml_quat_rpy(out->q, rpy);
  return rc;
}

/* The <axis xyz> of n, normalised (default x, as URDF). */
static int read_axis(xml_ctx *c, xml_node *n, double a[3]) {
  a[0] = 1, a[1] = 0, a[2] = 0;
  xml_node *ax = xml_child(n, "axis");
  if (!ax) return KS_OK;
  int rc = xml_numbers(c, ax, "xyz", a, 3, 3, NULL, NULL);
  if (rc) return rc;
  double l = ks_vec3_norm(a);
  if (!(l > 1e-12)) return xml_fail(c, ax, "the axis must not be zero");
  ks_vec3_scale(a, a, 1 / l);
  return KS_OK;
}

/* Index of the link named name, -1 if none (u->by_name sorted). */
static int find_link(const urdf *u, const char *name) { return xml_names_find(u->by_name, u->nlink, name); }

/* A link's <inertial>. */
static int read_inertial(xml_ctx *c, urdf_link *l) {
  xml_node *in = xml_child(l->node, "inertial");
  if (!in) return KS_OK;
  xml_pose o;
  int rc = read_origin(c, in, "origin", &o);
  if (rc) return rc;
  xml_node *m = xml_child(in, "mass");
  if (!m) return xml_fail(c, in, "an <inertial> needs a <mass value=...>");
  const char *v = xml_get(m, "value");
  if (!v) return xml_fail(c, m, "required attribute 'value' is missing");
  if ((rc = xml_number(c, m, "value", &l->mass, NULL))) return rc;
  if (l->mass < 0) return xml_fail(c, m, "mass must not be negative, got %.17g", l->mass);
  xml_node *it = xml_child(in, "inertia");
  if (!it) return xml_fail(c, in, "an <inertial> needs an <inertia ixx=... ixy=... ixz=... iyy=... iyz=... izz=...>");
  static const char *const key[6] = {"ixx", "iyy", "izz", "ixy", "ixz", "iyz"};
  double I[6] = {0};
  for (int k = 0; k < 6; k++) {
    int present;
    if ((rc = xml_number(c, it, key[k], &I[k], &present))) return rc;
    if (!present && k < 3) return xml_fail(c, it, "required attribute '%s' is missing", key[k]);
  }
  if (l->mass == 0) return KS_OK; /* massless: merged or refused later */
  if ((rc = xml_check_inertia(c, it, "link", I))) return rc;
  xml_inertia_rotate(l->inertia, I, o.q);
  memcpy(l->com, o.p, sizeof l->com);
  l->massive = 1;
  return KS_OK;
}

/* The joint types of URDF and of the loop-joint extension (kanesim's names too). */
static int joint_type(const char *t, ks_joint_type *out) {
  if (!strcmp(t, "revolute") || !strcmp(t, "continuous")) *out = KS_JOINT_REVOLUTE;
  else if (!strcmp(t, "floating")) *out = KS_JOINT_FREE;
  else if (!strcmp(t, "prismatic") || !strcmp(t, "fixed") || !strcmp(t, "planar")) return ks_joint_type_from_name(t, out);
  else return -1;
  return 0;
}

/* A joint's <parent link=...> or <child link=...>: the link index. */
static int read_end(urdf *u, urdf_joint *j, const char *which, int *out) {
  xml_ctx *c = u->c;
  xml_node *e = xml_child(j->node, which);
  if (!e) return xml_fail(c, j->node, "a joint needs a <%s link=...>", which);
  const char *name;
  int rc = need_attr(c, e, "link", &name);
  if (rc) return rc;
  *out = find_link(u, name);
  if (*out < 0) return xml_fail(c, e, "unknown link '%s'", name);
  return KS_OK;
}

/* The elements of a joint that kanesim ignores, one warning each. */
static int ignore_joint_extras(xml_ctx *c, xml_node *jn) {
  static const struct {
    const char *name, *why;
  } extras[] = {{"limit", "kanesim enforces no joint limits (nor effort or velocity limits)"},
                {"dynamics", "joint damping and friction are not modelled"},
                {"safety_controller", "no controllers in kanesim"},
                {"calibration", "calibration does not change the dynamics"},
                {"mimic", "mimic couplings are not modelled: the joint moves freely"}};
  int rc = KS_OK;
  for (xml_node *k = jn->first; k && !rc; k = k->next)
    for (size_t e = 0; e < sizeof extras / sizeof extras[0]; e++)
      if (!strcmp(k->name, extras[e].name)) {
        xml_ignore(k);
        rc = xml_warn(c, k, "<%s> ignored: %s", k->name, extras[e].why);
      }
  return rc;
}

/* A <joint> (loop = 0) or <kanesim:loop_joint> (loop = 1). */
static int read_joint(urdf *u, xml_node *n, int loop, urdf_joint *j) {
  xml_ctx *c = u->c;
  const char *t;
  int rc;
  memset(j, 0, sizeof *j);
  j->node = n;
  j->child_origin = xml_pose_identity();
  if ((rc = need_attr(c, n, "name", &j->name)) || (rc = need_attr(c, n, "type", &t))) return rc;
  if (joint_type(t, &j->type) && (!loop || ks_joint_type_from_name(t, &j->type)))
    return xml_fail(c, n,
                    loop ? "unknown joint type '%s' (known: revolute, continuous, prismatic, fixed, floating, planar, "
                           "spherical, universal, cylindrical, distance)"
                         : "unknown joint type '%s' (known: revolute, continuous, prismatic, fixed, floating, planar)",
                    t);
  if ((rc = read_end(u, j, "parent", &j->parent)) || (rc = read_end(u, j, "child", &j->child))) return rc;
  if (j->parent == j->child) return xml_fail(c, n, "the joint connects link '%s' to itself", u->links[j->child].name);
  if (loop) {
    if ((rc = read_origin(c, n, "parent_origin", &j->origin)) ||
        (rc = read_origin(c, n, "child_origin", &j->child_origin)))
      return rc;
  } else if ((rc = read_origin(c, n, "origin", &j->origin))) {
    return rc;
  }
  if ((rc = read_axis(c, n, j->axis))) return rc;
  if (loop && j->type == KS_JOINT_DISTANCE) {
    double len;
    int present;
    if ((rc = xml_number(c, n, "length", &len, &present))) return rc;
    if (present && !(len > 0)) return xml_fail(c, n, "length must be positive, got %.17g", len);
    j->length = len;
    j->has_length = present;
  }
  return ignore_joint_extras(c, n);
}

/* ---------------------------------------------------------------------------
 * The tree.
 * ------------------------------------------------------------------------- */

/* Place link l (its parent placed): owner body, pose in it, world pose at q = 0. */
static int place_link(urdf *u, int li) {
  xml_ctx *c = u->c;
  urdf_link *l = &u->links[li];
  l->state = 2;
  if (l->parent_joint < 0) {
    l->world = xml_pose_identity();
    l->in_owner = xml_pose_identity();
    if (!strcmp(l->name, "world")) {
      l->owner = l->owner_link = -1;
      return KS_OK;
    }
    if (!l->massive)
      return xml_fail(c, l->node,
                      "root link '%s' has no mass: it would float on a free joint, and kanesim bodies need mass > 0 "
                      "(give it an <inertial>, or name a fixed root 'world')",
                      l->name);
    l->owner = l->body;
    l->owner_link = li;
    return KS_OK;
  }
  urdf_joint *j = &u->joints[l->parent_joint];
  const urdf_link *pl = &u->links[j->parent];
  l->world = xml_pose_mul(&pl->world, &j->origin);
  if (!strcmp(l->name, "world"))
    return xml_fail(c, j->node, "link 'world' is the ground: it cannot be the child of joint '%s'", j->name);
  if (l->massive) {
    l->owner = l->body;
    l->owner_link = li;
    l->in_owner = xml_pose_identity();
  } else if (j->type == KS_JOINT_FIXED) { /* merged into the link it hangs from */
    l->owner = pl->owner;
    l->owner_link = pl->owner_link;
    l->in_owner = xml_pose_mul(&pl->in_owner, &j->origin);
    j->merged = 1;
  } else {
    return xml_fail(c, l->node,
                    "link '%s' has no mass but moves on %s joint '%s': kanesim bodies need mass > 0 (give it an "
                    "<inertial>)",
                    l->name, ks_joint_type_name(j->type), j->name);
  }
  return KS_OK;
}

/* Place every link, parents first, refusing cycles. */
static int place_links(urdf *u) {
  int *path = malloc((size_t)(u->nlink ? u->nlink : 1) * sizeof *path);
  if (!path) return xml_fail_memory(u->c);
  int rc = KS_OK;
  for (int i = 0; i < u->nlink && !rc; i++) {
    int np = 0, k = i, at_root = 0;
    while (u->links[k].state == 0) { /* walk up to a placed link or a root */
      u->links[k].state = 1;
      path[np++] = k;
      int pj = u->links[k].parent_joint;
      if (pj < 0) {
        at_root = 1;
        break;
      }
      k = u->joints[pj].parent;
    }
    if (!at_root && u->links[k].state == 1) { /* back on this walk's own path */
      const urdf_joint *j = &u->joints[u->links[k].parent_joint];
      rc = xml_fail(u->c, j->node,
                    "the links form a cycle through joint '%s' (link '%s' is its own ancestor): URDF links form a "
                    "tree; close a loop with <kanesim:loop_joint>",
                    j->name, u->links[k].name);
      break;
    }
    for (int p = np - 1; p >= 0 && !rc; p--) rc = place_link(u, path[p]);
  }
  free(path);
  return rc;
}

/* The joint frame f (a pose in link l's frame) on the body carrying l:
 * position from the body's mass centre in body axes (ground: world), rotation frame -> body. */
static void frame_on(const urdf *u, int l, const xml_pose *f, double pos[3], double rot[4]) {
  const urdf_link *lk = &u->links[l];
  xml_pose p = xml_pose_mul(&lk->in_owner, f);
  memcpy(pos, p.p, sizeof p.p);
  if (lk->owner_link >= 0) ks_vec3_sub(pos, pos, u->links[lk->owner_link].com);
  memcpy(rot, p.q, sizeof p.q);
  xml_quat_unit(rot);
}

/* The scene joint of a URDF or loop joint. */
static int add_joint(urdf *u, const urdf_joint *j) {
  xml_ctx *c = u->c;
  int k = xml_add_joint(c, j->node, j->name, j->type);
  if (k < 0) return k;
  ks_scene_joint *sj = &c->s->joints[k];
  const urdf_link *pl = &u->links[j->parent], *cl = &u->links[j->child];
  sj->parent = pl->owner;
  sj->child = cl->owner;
  if (sj->parent == sj->child)
    return xml_fail(c, j->node, "the joint connects links '%s' and '%s', which are one body (joined by fixed joints to massless links)",
                    pl->name, cl->name);
  xml_pose a = xml_pose_identity();
  if (sj->nq == 1 || j->type == KS_JOINT_PLANAR || j->type == KS_JOINT_UNIVERSAL || j->type == KS_JOINT_CYLINDRICAL)
    xml_quat_z_to(a.q, j->axis); /* the joint's z along the URDF axis */
  xml_pose fp = xml_pose_mul(&j->origin, &a), fc = xml_pose_mul(&j->child_origin, &a);
  frame_on(u, j->parent, &fp, sj->parent_pos, sj->parent_rot);
  frame_on(u, j->child, &fc, sj->child_pos, sj->child_rot);
  sj->length = j->length;
  sj->has_length = j->has_length;
  return KS_OK;
}

/* The automatic joint of a root link other than world: free, or fixed by <kanesim:root>. */
static int add_root_joint(urdf *u, int li, ks_joint_type t) {
  const urdf_link *l = &u->links[li];
  char name[512];
  snprintf(name, sizeof name, "%s_%s", l->name, t == KS_JOINT_FREE ? "floating" : "fixed");
  int k = xml_add_joint(u->c, l->node, name, t);
  if (k < 0) return k;
  ks_scene_joint *sj = &u->c->s->joints[k];
  sj->parent = -1;
  sj->child = l->body;
  ks_vec3_scale(sj->child_pos, l->com, -1);
  return KS_OK;
}

/* ---------------------------------------------------------------------------
 * The kanesim: extension elements.
 * ------------------------------------------------------------------------- */

/* <kanesim:initial joint=NAME q0="..." u0="...">. */
static int read_initial(xml_ctx *c, xml_node *n) {
  const char *name;
  int rc = need_attr(c, n, "joint", &name);
  if (rc) return rc;
  ks_scene *s = c->s;
  int k = -1;
  for (int i = 0; i < s->njoint && k < 0; i++)
    if (!strcmp(s->joints[i].name, name)) k = i;
  if (k < 0) return xml_fail(c, n, "unknown joint '%s'", name);
  ks_scene_joint *j = &s->joints[k];
  for (int w = 0; w < 2; w++) {
    const char *attr = w ? "u0" : "q0";
    int want = w ? j->nu : j->nq, got = 0, present;
    double v[7];
    if (!xml_get(n, attr)) continue;
    if (want == 0)
      return xml_fail(c, n, "attribute %s: joint '%s' is a %s joint: it has no coordinates", attr, name,
                      ks_joint_type_name(j->type));
    if ((rc = xml_numbers(c, n, attr, v, want, want, &got, &present))) return rc;
    if (!w) {
      double *qq = j->type == KS_JOINT_SPHERICAL ? v : j->type == KS_JOINT_FREE ? v + 3 : NULL;
      if (qq) {
        double len = sqrt(qq[0] * qq[0] + qq[1] * qq[1] + qq[2] * qq[2] + qq[3] * qq[3]);
        if (!(fabs(len - 1) <= QUAT_TOL))
          return xml_fail(c, n, "attribute q0: the quaternion [w x y z] must have unit length (within %g), its length is %.17g",
                          QUAT_TOL, len);
        xml_quat_unit(qq);
      }
      memcpy(j->q0, v, (size_t)want * sizeof *v);
      j->has_q0 = 1;
    } else {
      memcpy(j->u0, v, (size_t)want * sizeof *v);
      j->has_u0 = 1;
    }
  }
  return KS_OK;
}

/* <kanesim:simulation t_end dt_out>. */
static int read_simulation(xml_ctx *c, xml_node *n) {
  ks_scene *s = c->s;
  int rc = xml_number(c, n, "t_end", &s->t_end, &s->has_t_end);
  if (!rc && s->has_t_end && !(s->t_end > 0)) rc = xml_fail(c, n, "t_end must be positive, got %.17g", s->t_end);
  if (!rc) rc = xml_number(c, n, "dt_out", &s->dt_out, &s->has_dt_out);
  if (!rc && s->has_dt_out && !(s->dt_out > 0)) rc = xml_fail(c, n, "dt_out must be positive, got %.17g", s->dt_out);
  return rc;
}

/* Why an element of a URDF is not read (the warning's tail). */
static const char *urdf_hint(const xml_node *n) {
  if (!strcmp(n->name, "visual") || !strcmp(n->name, "collision")) return "kanesim draws nothing and has no contact";
  if (!strcmp(n->name, "material") || !strcmp(n->name, "gazebo") || !strcmp(n->name, "transmission"))
    return "not part of the dynamics";
  if (!strncmp(n->name, "kanesim:", 8))
    return "not a kanesim extension element (known: kanesim:loop_joint, kanesim:initial, kanesim:root, "
           "kanesim:gravity, kanesim:simulation)";
  return NULL;
}

/* ---------------------------------------------------------------------------
 * The import.
 * ------------------------------------------------------------------------- */

/* Links and joints of the document into u; then the scene. */
static int import(urdf *u, xml_node *robot) {
  xml_ctx *c = u->c;
  ks_scene *s = c->s;
  int rc, nl = 0, nj = 0;
  for (xml_node *n = robot->first; n; n = n->next) {
    nl += !strcmp(n->name, "link");
    nj += !strcmp(n->name, "joint") || !strcmp(n->name, "kanesim:loop_joint");
  }
  u->links = calloc((size_t)(nl ? nl : 1), sizeof *u->links);
  u->by_name = calloc((size_t)(nl ? nl : 1), sizeof *u->by_name);
  u->joints = calloc((size_t)(nj ? nj : 1), sizeof *u->joints);
  if (!u->links || !u->by_name || !u->joints) return xml_fail_memory(c);

  const char *title = xml_get(robot, "name");
  if (title && (rc = xml_set_title(c, title))) return rc;

  /* links: bodies in document order */
  for (xml_node *n = robot->first; n; n = n->next) {
    if (strcmp(n->name, "link")) continue;
    n->known = 1;
    urdf_link *l = &u->links[u->nlink];
    l->node = n;
    l->parent_joint = -1;
    l->body = l->owner = l->owner_link = -1;
    if ((rc = need_attr(c, n, "name", &l->name))) return rc;
    u->by_name[u->nlink] = (xml_name){l->name, u->nlink};
    u->nlink++;
    if ((rc = read_inertial(c, l))) return rc;
    if (!strcmp(l->name, "world")) {
      if (l->massive && (rc = xml_warn(c, n, "the inertial of link 'world' is ignored: it is the ground"))) return rc;
      l->massive = 0;
      continue;
    }
    if (!l->massive) continue;
    int b = xml_add_body(c, n, l->name);
    if (b < 0) return b;
    l->body = b;
    ks_scene_body *sb = &s->bodies[b];
    sb->mass = l->mass;
    memcpy(sb->inertia, l->inertia, sizeof sb->inertia);
  }
  if (!u->nlink) return xml_fail(c, robot, "a robot needs at least one <link>");
  xml_names_sort(u->by_name, u->nlink);
  for (int i = 1; i < u->nlink; i++)
    if (!strcmp(u->by_name[i - 1].name, u->by_name[i].name))
      return xml_fail(c, u->links[u->by_name[i].index].node, "duplicate link name '%s' (also line %d)",
                      u->by_name[i].name, u->links[u->by_name[i - 1].index].node->line);

  /* joints: URDF joints, then loop joints */
  for (int pass = 0; pass < 2; pass++)
    for (xml_node *n = robot->first; n; n = n->next) {
      if (strcmp(n->name, pass ? "kanesim:loop_joint" : "joint")) continue;
      n->known = 1;
      urdf_joint *j = &u->joints[u->njoint];
      if ((rc = read_joint(u, n, pass, j))) return rc;
      u->njoint++;
      if (pass) continue;
      urdf_link *cl = &u->links[j->child];
      if (cl->parent_joint >= 0)
        return xml_fail(c, xml_child(n, "child"),
                        "link '%s' is already the child of joint '%s' (line %d): URDF links form a tree; close a loop "
                        "with <kanesim:loop_joint>",
                        cl->name, u->joints[cl->parent_joint].name, u->joints[cl->parent_joint].node->line);
      cl->parent_joint = u->njoint - 1;
    }
  if ((rc = place_links(u))) return rc;

  /* bodies' initial pose guesses: the model at q = 0 */
  for (int i = 0; i < u->nlink; i++) {
    const urdf_link *l = &u->links[i];
    if (l->body < 0) continue;
    ks_scene_body *sb = &s->bodies[l->body];
    double off[3];
    ks_quat_rotate(off, l->world.q, l->com);
    ks_vec3_add(sb->position, l->world.p, off);
    memcpy(sb->rotation, l->world.q, sizeof sb->rotation);
    xml_quat_unit(sb->rotation);
    sb->has_position = sb->has_rotation = 1;
  }

  /* root joints, then the URDF joints, then the loop joints */
  xml_node *root_opt = NULL;
  for (xml_node *n = robot->first; n; n = n->next)
    if (!strcmp(n->name, "kanesim:root")) {
      n->known = 1;
      if (root_opt && (rc = xml_warn(c, n, "a second <kanesim:root> is ignored (the first is at line %d)", root_opt->line)))
        return rc;
      if (!root_opt) root_opt = n;
    }
  ks_joint_type root_type = KS_JOINT_FREE;
  if (root_opt) {
    const char *t;
    if ((rc = need_attr(c, root_opt, "type", &t))) return rc;
    if (!strcmp(t, "fixed")) root_type = KS_JOINT_FIXED;
    else if (strcmp(t, "floating"))
      return xml_fail(c, root_opt, "unknown root type '%s' (known: floating, fixed)", t);
  }
  for (int i = 0; i < u->nlink; i++)
    if (u->links[i].parent_joint < 0 && u->links[i].body >= 0 && (rc = add_root_joint(u, i, root_type))) return rc;
  for (int i = 0; i < u->njoint; i++)
    if (!u->joints[i].merged && (rc = add_joint(u, &u->joints[i]))) return rc;

  /* the other extension elements */
  for (xml_node *n = robot->first; n; n = n->next) {
    if (!strcmp(n->name, "kanesim:initial")) {
      n->known = 1;
      if ((rc = read_initial(c, n))) return rc;
    } else if (!strcmp(n->name, "kanesim:gravity")) {
      n->known = 1;
      if ((rc = xml_numbers(c, n, "xyz", s->gravity, 3, 3, NULL, NULL))) return rc;
      if (!xml_get(n, "xyz")) return xml_fail(c, n, "required attribute 'xyz' is missing");
    } else if (!strcmp(n->name, "kanesim:simulation")) {
      n->known = 1;
      if ((rc = read_simulation(c, n))) return rc;
    }
  }
  return xml_warn_unused(c, robot, urdf_hint);
}

/* Import a URDF document (root <robot>) into c->s. */
int ks_urdf_import(xml_doc *d, xml_ctx *c) {
  urdf u = {c, NULL, 0, NULL, 0, NULL};
  c->s->gravity[2] = -URDF_GRAVITY;
  int rc = import(&u, xml_root(d));
  free(u.links);
  free(u.joints);
  free(u.by_name);
  return rc;
}
