/* Joint type tables: coordinate, rate and constraint counts, units and contract names. */
#include "kanesim/scene.h"

#include <string.h>

/* One row per joint type, in ks_joint_type order; q: each coordinate's kind,
 * 'a' an angle (rad, its rate rad/s), 'l' a length (m, m/s), 'q' a quaternion
 * component (its rates the three of ω, rad/s); u: each rate's, 'a' or 'l'. */
typedef struct {
  const char *name;
  int nq, nu, ncon;
  const char *q, *u;
} joint_type_info;

static const joint_type_info joint_types[KS_JOINT_NTYPES] = {
    [KS_JOINT_REVOLUTE] = {"revolute", 1, 1, 5, "a", "a"},
    [KS_JOINT_PRISMATIC] = {"prismatic", 1, 1, 5, "l", "l"},
    [KS_JOINT_SPHERICAL] = {"spherical", 4, 3, 3, "qqqq", "aaa"},
    [KS_JOINT_UNIVERSAL] = {"universal", 2, 2, 4, "aa", "aa"},
    [KS_JOINT_CYLINDRICAL] = {"cylindrical", 2, 2, 4, "la", "la"},
    [KS_JOINT_PLANAR] = {"planar", 3, 3, 3, "lla", "lla"},
    [KS_JOINT_FIXED] = {"fixed", 0, 0, 6, "", ""},
    [KS_JOINT_FREE] = {"free", 7, 6, 0, "lllqqqq", "lllaaa"},
    [KS_JOINT_DISTANCE] = {"distance", 0, 0, 1, "", ""},
};

/* 1 when t is one of the contract's joint types. */
static int joint_type_valid(ks_joint_type t) { return (int)t >= 0 && t < KS_JOINT_NTYPES; }

/* Number of joint coordinates of a joint type (0 for an invalid type). */
int ks_joint_type_nq(ks_joint_type t) { return joint_type_valid(t) ? joint_types[t].nq : 0; }

/* Number of joint rates of a joint type (0 for an invalid type). */
int ks_joint_type_nu(ks_joint_type t) { return joint_type_valid(t) ? joint_types[t].nu : 0; }

/* Number of constraint rows a joint type imposes between two rigid bodies. */
int ks_joint_type_ncon(ks_joint_type t) { return joint_type_valid(t) ? joint_types[t].ncon : 0; }

/* Unit of coordinate i (rate: of rate i) of a joint type (scene.h). */
const char *ks_joint_coord_unit(ks_joint_type t, int rate, int i) {
  if (!joint_type_valid(t) || i < 0 || i >= (rate ? joint_types[t].nu : joint_types[t].nq)) return NULL;
  char kind = (rate ? joint_types[t].u : joint_types[t].q)[i];
  if (kind == 'q') return "quaternion";
  if (kind == 'a') return rate ? "rad/s" : "rad";
  return rate ? "m/s" : "m";
}

/* Contract name of a joint type ("revolute", ...); "unknown" for an invalid type. */
const char *ks_joint_type_name(ks_joint_type t) {
  return joint_type_valid(t) ? joint_types[t].name : "unknown";
}

/* Joint type of a contract name: 0 and *t set, or KS_ERR_ARGUMENT if unknown. */
int ks_joint_type_from_name(const char *name, ks_joint_type *t) {
  for (int i = 0; name && i < KS_JOINT_NTYPES; i++) {
    if (!strcmp(name, joint_types[i].name)) {
      *t = (ks_joint_type)i;
      return KS_OK;
    }
  }
  return KS_ERR_ARGUMENT;
}
