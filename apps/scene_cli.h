/* Loading a scene for a subcommand: parse, validate, compile; warnings and
 * the assembly report on stderr, errors as one `error:` line. */
#ifndef KANESIM_APPS_SCENE_CLI_H
#define KANESIM_APPS_SCENE_CLI_H

#include "kanesim/model.h"

/* Load a scene into a scene and a model. path: a JSON file; "-": JSON on
 * standard input; "gen:NAME:KEY=V:..": a generated scene built in memory
 * (ks_cli_gen_scene); NULL: the embedded default scene. flags: the scene
 * loader's (KS_SCENE_STRICT: an unknown key is the error; generated scenes
 * have only known keys). Returns 0, or 1 after printing the error. */
int ks_cli_load(const char *path, int flags, ks_scene **scene, ks_model **model);

/* The scene of a generator spec "gen:chain:n=N", "gen:tree:depth=D:branching=B",
 * "gen:ladder|fourbars|rope|ropeladder:n=N": chain through ks_gen_chain_scene
 * (no JSON text), the others through their ks_gen_*_write into memory and
 * ks_scene_load_string. Returns 0, or 1 after one error line. */
int ks_cli_gen_scene(const char *spec, ks_scene **scene);

/* 1 if spec names a generated scene ("gen:" first). */
int ks_cli_is_gen(const char *spec);

/* 1 if output (a path, not "-") exists and is the same file as the scene
 * (a path, or "-": standard input), by device and inode: a symbolic or hard
 * link is the same file. */
int ks_cli_same_file(const char *scene, const char *output);

#endif
