/* paths.h - where files named by a design are found, not from the working directory:
 * a relative path in a design resolves against the design file's folder, and a bare
 * name of shipped data (a material, a wire table, an action) under the data
 * directory (docs/architecture.md, "Data files"). Pure string and stat work: the
 * caller reads the environment and passes VCOIL_DATA down. */
#ifndef VC_CORE_PATHS_H
#define VC_CORE_PATHS_H

#include <stddef.h>

#include "core/error.h"

enum { VC_PATH_MAX = 1024 };

/* The data directory of a library caller that names none: the source tree's, with the
 * source tree as the working directory (vc_path_data_dir's last rule). The one place
 * this is spelled. */
#define VC_PATH_DATA_DEFAULT "data"

/* The folder part of `path` ("" when it has none, "/" for a file in the root). */
void vc_path_dir(const char *path, char *out, size_t size);
/* `rel` against the folder `base`: rel itself when absolute or base is "".
 * VC_ERR_INPUT when the result does not fit. */
vc_status vc_path_join(const char *base, const char *rel, char *out, size_t size, vc_error *err);
/* The shipped data directory: `override` when non-empty (VCOIL_DATA; it must be a
 * folder); else "data" when the working directory holds data/materials (run from the
 * source tree); else, from the running program's path `exe` (may be NULL), the first of
 * exe/../share/vcoil (after `make install`) and exe/../data (build/vcoil in the source
 * tree) that holds materials/; else "data" (the source tree as working directory). */
vc_status vc_path_data_dir(const char *override, const char *exe, char *out, size_t size,
                           vc_error *err);
/* A design's reference to a shipped file: a name without '/' is
 * data_dir/kind/name.ext ("1010" -> data/materials/1010.csv); anything with a '/' is a
 * path, resolved against the design's folder `base`. */
vc_status vc_path_data_ref(const char *data_dir, const char *base, const char *kind,
                           const char *name, const char *ext, char *out, size_t size,
                           vc_error *err);

#endif
