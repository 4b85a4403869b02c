/* SPDX-License-Identifier: GPL-2.0-or-later
 * The Cloud material (thesis chapter 6, DESIGN pipeline steps 4-6): closed
 * meshes bound media whose extinction is Density * A(x), A the texture
 * stack's alpha channel, and whose albedo is the stack's colour c(x).
 *
 * Camera rays carry "cloud memory" slots (CloudSlots), one per cloud the
 * ray is inside, opened and closed at the crossings of the face list; the
 * segment between two crossings is ray-marched on a grid fixed along the ray
 * (cloud_march).  Shadow rays attenuate through every cloud they cross
 * (shadow.c's shadow march).  clouds.c prepares the clouds (its stages:
 * clouds_object.c, clouds_empty_grid.c, clouds_estimate.c), clouds_slots.c
 * keeps the slots, cloud_march.c marches; both marches ask medium.h for the
 * medium.
 *
 * Everything here is read-only after cloud_prepare and thread-safe; the
 * per-sample state lives on the caller's stack, the counters in shi->stats. */
#ifndef CLOUDS_H
#define CLOUDS_H

#include "shading.h"

/* At most this many clouds overlap on one camera ray; further ones are
 * ignored there (a warning at prepare time says so when the scene has more
 * cloud objects).  Each slot costs a texture-stack evaluation per sample, so
 * deeper overlaps are not a realistic scene. */
#define CLOUD_MAX_SLOTS 32

/* A cloud segment is marched with at most this many samples: a step finer
 * than 1/10000 of the cloud's extent changes no image less than 10000 pixels
 * across, and the cap turns an absurd SampStep into a bounded render time
 * (the step is widened at prepare time, with a warning naming the material). */
#define CLOUD_MAX_SEGMENT_SAMPLES 10000

/* One object whose faces bound a medium. */
typedef struct CloudObject {
  int object;                  /* object id */
  int closed;                  /* every edge joins exactly two consistently wound faces */
  int flipped;                 /* closed with normals pointing inward */
  float bmin[3], bmax[3];      /* world bounds of its faces: no medium lies outside */
  float texloc[3], texsize[3]; /* Orco texture space of its mesh */
  double orco[3][4];           /* world -> Orco: (imat p - texloc) / texsize, in one affine map */
  /* provably empty space (issue 8): a coarse grid over the bounds whose cells
   * are 1 where the texture stack's Alpha is 0 everywhere (tex_stack_alpha_bounds);
   * NULL when the cloud has no texture, no empty cell or skipping is off */
  unsigned char *empty;
  uint64_t cells_bounded; /* cells whose bound was computed (the grid, kept or not) */
  uint64_t cells_dense;   /* cells shown not empty by their centre's Alpha, left unbounded */
  uint64_t cells_proven;  /* cells proven empty (the grid, kept or not) */
  const MaterialRen *empty_mr; /* the material the grid is bounded for */
  double empty_org[3], empty_size[3], empty_inv[3]; /* cell of world p: floor((p - org) * inv) */
} CloudObject;

/* Cells of the empty-space grid along each axis of a cloud's bounds: 16^3
 * bounds would cost ~4 ms per cloud (~1 us each, three slots; on all
 * threads; cells whose centre is dense skip theirs) and
 * resolve the Blend spheres that shape smoke (thesis appendix 3) to 1/16 of
 * the cloud. */
#define CLOUD_EMPTY_CELLS 16

typedef struct CloudSet {
  CloudObject *objects;
  int totcloud;
  double samples_estimated; /* volume + shadow march samples of a frame, estimated at
                             * prepare (cloud_prepare) */
  int *object_cloud; /* object id -> index in objects, -1 when not a cloud */
  int camera_outside; /* no camera ray starts inside a cloud's bounds: cloud_slots_begin
                       * opens nothing (a perspective camera away from every cloud) */
} CloudSet;

/* One open medium on a ray: a cloud slot of the thesis's cloud memory. */
typedef struct CloudSlot {
  int cloud;              /* index in CloudSet.objects */
  const MaterialRen *mr;  /* the Cloud material of the face it was entered by */
  double t0;              /* where the medium began on the ray */
  double tlimit;          /* where the ray leaves the cloud's bounds: the medium ends there at the latest */
} CloudSlot;

typedef struct CloudSlots {
  int n;
  CloudSlot s[CLOUD_MAX_SLOTS];
} CloudSlots;

/* What a camera sample has composited so far: C += T a L, T *= 1 - a, and the
 * clouds' own share (the Cloud pass: premultiplied RGB and alpha sum T a). */
typedef struct CloudAccum {
  float C[3];
  double T; /* double: a thin medium (sigma len ~ 1e-9) still lowers it */
  float cloud[4];
} CloudAccum;

/* The channels a medium's texture stack starts from: its material's own. */
static inline TexChannels cloud_base_channels(const Material *ma)
{
  return (TexChannels){{ma->color[0], ma->color[1], ma->color[2]}, ma->alpha, ma->emit,
                       ma->ref, ma->spec, (float)ma->hard, ma->amb};
}

/* Whether cell (x, y, z) of cloud co's empty grid is provably empty (the grid
 * is settled in full by cloud_prepare). */
static inline int cloud_cell_empty(const CloudObject *co, int x, int y, int z)
{
  return co->empty[((size_t)z * CLOUD_EMPTY_CELLS + y) * CLOUD_EMPTY_CELLS + x];
}

/* Cells of every cloud's empty grid bounded, shown not empty by their
 * centre and proven empty (0 for NULL; clouds_empty_grid.c). */
uint64_t cloud_cells_bounded(const CloudSet *cs);
uint64_t cloud_cells_dense(const CloudSet *cs);
uint64_t cloud_cells_proven(const CloudSet *cs);

/* A frame whose clouds are estimated to need more samples than this (volume
 * and shadow march together) is warned about at prepare, naming the
 * material: 1e9 samples are minutes of marching on a few cores (0.1-1 us
 * each). */
#define CLOUD_WARN_SAMPLES 1e9

/* Collect the cloud objects of the render (objects with a face using a Cloud
 * material), check that their meshes are closed (warning naming the object
 * otherwise), find their bounds and orientation, and fix each Cloud
 * material's effective steps in re->mats (SampStep and ShadStep widened to
 * CLOUD_MAX_SEGMENT_SAMPLES per cloud extent, with a warning).  Estimates
 * the frame's samples (samples_estimated) and warns, naming the material
 * and object, when a cloud's exceed CLOUD_WARN_SAMPLES.  Needs
 * re->tracer.  Returns NULL with *r_failed = 0 when the render has no cloud
 * (or use_clouds is off), NULL with *r_failed = 1 and the scene error set
 * when out of memory. */
CloudSet *cloud_prepare(RE_Render *re, int *r_failed);
void cloud_free(CloudSet *cs);

/* ---- the cloud memory (clouds_slots.c) ---- */

/* Whether hit h is a cloud boundary the render marches (clouds on). */
int cloud_is_boundary(const RE_Render *re, const RayHit *h);

/* Open a slot for every cloud whose medium contains the start of the
 * camera ray, shi->orig + tmin * shi->view (a camera inside clouds), with
 * the medium beginning there.  sl is reset first. */
void cloud_slots_begin(ShadeInput *shi, CloudSlots *sl, float tmin);

/* The camera ray crosses cloud boundary h: open the cloud's slot (entering)
 * or close it (leaving), by the face's orientation for closed meshes and by
 * parity for open ones. */
void cloud_slots_cross(ShadeInput *shi, CloudSlots *sl, const RayHit *h);

/* Close the slots whose medium ends (tlimit) at or before t. */
void cloud_slots_close_at(CloudSlots *sl, double t);

/* Where orig + t dir leaves the box [bmin, bmax] (slab method; +inf when dir
 * runs parallel inside a slab; 0 when it starts beyond). */
double cloud_box_exit(const float bmin[3], const float bmax[3], const float orig[3],
                      const float dir[3]);

/* ---- the march (cloud_march.c) ---- */

/* March the open slots along the camera ray of shi over [ta, tb] and
 * composite into acc (thesis 6.2-6.4):
 *   samples at t_k = (k + offset) * SampStep, each weighting the length len
 *   of its cell inside the segment; sigma_t = sum_slots Density * A(x);
 *   a = 1 - exp(-sigma_t * len);
 *   L = c * sum_lamps E * falloff * spot * phase * T_shadow
 *       + Amb * ambient * c + Emission * Emit * c      (colours mixed by density)
 *   C += T a L; T *= 1 - a.
 * Slots whose tlimit falls inside the segment end there (and are removed).
 * Returns 0 when T has fallen below t_stop (or a material's depth cutoff):
 * the caller stops the sample. */
int cloud_march(ShadeInput *shi, CloudSlots *sl, double ta, double tb, float t_stop,
                CloudAccum *acc);

/* The Cloud material of cloud `cloud`'s medium (that of its first Cloud face). */
const MaterialRen *cloud_material(const RE_Render *re, int cloud);

#endif
