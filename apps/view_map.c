/* Mapping a run's columns onto a model for the viewer (view_map.h). */
#include "view_map.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "commands.h"

/* Column of NAME + suffix in run, -1 if none. */
static int column_of(const ks_view_run *run, const char *name, const char *suffix) {
  size_t n = strlen(name), k = strlen(suffix);
  char stack[256], *buf = n + k < sizeof stack ? stack : malloc(n + k + 1);
  if (!buf) return -1;
  memcpy(buf, name, n);
  memcpy(buf + n, suffix, k + 1);
  int c = ks_view_run_column(run, buf);
  if (buf != stack) free(buf);
  return c;
}

/* First of the k columns NAME + suffixes[i] and 1 if they all follow it in order; 0 if none is there; -1
 * (with *which the first missing one) if only some are or they are out of order. */
static int column_group(const ks_view_run *run, const char *name, const char *const *suffixes, int k, int *first,
                        const char **which) {
  int c0 = column_of(run, name, suffixes[0]), found = 0;
  *which = NULL;
  for (int i = 0; i < k; i++) {
    int c = column_of(run, name, suffixes[i]);
    found += c >= 0;
    if ((c < 0 || (c0 >= 0 && c != c0 + i)) && !*which) *which = suffixes[i];
  }
  *first = c0;
  return found == 0 ? 0 : *which ? -1 : 1;
}

/* What kind of object a column suffix belongs to: 1 a body, 2 a joint, 0 neither ("t", "T", "V"). */
static int suffix_kind(const char *suffix) {
  static const char *body[] = {"x", "y", "z", "qw", "qx", "qy", "qz"};
  static const char *joint[] = {"Fx", "Fy", "Fz", "Mx", "My", "Mz", "drive"};
  for (size_t i = 0; i < sizeof body / sizeof body[0]; i++)
    if (!strcmp(suffix, body[i])) return 1;
  for (size_t i = 0; i < sizeof joint / sizeof joint[0]; i++)
    if (!strcmp(suffix, joint[i])) return 2;
  if ((suffix[0] == 'q' || suffix[0] == 'u' || suffix[0] == 'a') && strspn(suffix + 1, "0123456789") == strlen(suffix + 1))
    return 2;
  return 0;
}

/* Every body or joint column of run names an object of s; else one error line. */
static int check_foreign(const ks_scene *s, const ks_view_run *run, const char *model_path) {
  for (int i = 1; i < run->ncol; i++) {
    const char *nm = run->names[i], *dot = strrchr(nm, '.');
    int kind = dot ? suffix_kind(dot + 1) : 0;
    if (!kind) continue;
    size_t len = (size_t)(dot - nm);
    char stack[256], *obj = len < sizeof stack ? stack : malloc(len + 1);
    if (!obj) return ks_cli_error("%s: out of memory", run->path);
    memcpy(obj, nm, len);
    obj[len] = '\0';
    int known = kind == 1 ? ks_scene_body_index(s, obj) >= 0 : ks_scene_joint_index(s, obj) >= 0;
    int rc = known ? 0
                   : ks_cli_error("%s: column '%s': the model %s has no %s '%s' (the run is of another model)",
                                  run->path, nm, model_path, kind == 1 ? "body" : "joint", obj);
    if (obj != stack) free(obj);
    if (rc) return rc;
  }
  return 0;
}

/* Find the columns of s's bodies and joints in run (view_map.h). */
int ks_view_map_build(const ks_scene *s, const ks_view_run *run, const char *model_path, ks_view_map *map) {
  static const char *pos[] = {".x", ".y", ".z"}, *quat[] = {".qw", ".qx", ".qy", ".qz"},
                    *load[] = {".Fx", ".Fy", ".Fz"};
  memset(map, 0, sizeof *map);
  map->body_pos = malloc(sizeof(int) * (size_t)(s->nbody ? s->nbody : 1));
  map->body_quat = malloc(sizeof(int) * (size_t)(s->nbody ? s->nbody : 1));
  map->joint_load = malloc(sizeof(int) * (size_t)(s->njoint ? s->njoint : 1));
  if (!map->body_pos || !map->body_quat || !map->joint_load) return ks_cli_error("%s: out of memory", run->path);
  if (check_foreign(s, run, model_path)) return 1;
  int nquat = 0, nload = 0, first_quat = -1, first_noquat = -1, first_load = -1, first_noload = -1;
  const char *which = NULL;
  for (int b = 0; b < s->nbody; b++) {
    const char *nm = s->bodies[b].name;
    if (column_group(run, nm, pos, 3, &map->body_pos[b], &which) != 1)
      return ks_cli_error("%s: no column '%s%s' for body '%s' of %s: the run is not of this model (or a column "
                          "was lost)", run->path, nm, which ? which : ".x", nm, model_path);
    int g = column_group(run, nm, quat, 4, &map->body_quat[b], &which);
    if (g < 0) return ks_cli_error("%s: body '%s' has some orientation columns but not '%s%s'", run->path, nm, nm, which);
    if (g) nquat++, first_quat = first_quat < 0 ? b : first_quat;
    else first_noquat = first_noquat < 0 ? b : first_noquat, map->body_quat[b] = -1;
  }
  for (int j = 0; j < s->njoint; j++) {
    const char *nm = s->joints[j].name;
    int g = column_group(run, nm, load, 3, &map->joint_load[j], &which);
    if (g < 0) return ks_cli_error("%s: joint '%s' has some load columns but not '%s%s'", run->path, nm, nm, which);
    if (g) nload++, first_load = first_load < 0 ? j : first_load;
    else first_noload = first_noload < 0 ? j : first_noload, map->joint_load[j] = -1;
  }
  if (nquat && nquat < s->nbody)
    return ks_cli_error("%s: body '%s' has orientation columns (--poses), body '%s' has none", run->path,
                        s->bodies[first_quat].name, s->bodies[first_noquat].name);
  if (nload && nload < s->njoint)
    return ks_cli_error("%s: joint '%s' has load columns (--reactions), joint '%s' has none", run->path,
                        s->joints[first_load].name, s->joints[first_noload].name);
  map->poses = s->nbody > 0 && nquat == s->nbody;
  map->loads = s->njoint > 0 && nload == s->njoint;
  return 0;
}

/* Free the arrays of map. */
void ks_view_map_free(ks_view_map *map) {
  free(map->body_pos);
  free(map->body_quat);
  free(map->joint_load);
  map->body_pos = map->body_quat = map->joint_load = NULL;
}
