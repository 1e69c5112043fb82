/* image.h — voxel images as shapes (raw or HDF5), read while the case is
 * parsed.  Private to core/case. */
#ifndef RDSPH_CASE_IMAGE_H
#define RDSPH_CASE_IMAGE_H

#include "case.h"
#include "node.h"

/* Read the image that node n describes into s (kind image): its voxels
 * over the domain box.  Paths are relative to case_file's directory. */
int rdsph_image_load(rdsph_shape *s, rdsph_node *n, int dim, const char *case_file, rdsph_err *e);

#endif
