/* SPDX-License-Identifier: GPL-2.0-or-later
 * OpenVDB files (see voxel_file.h): a FloatGrid or Vec3SGrid read through
 * Debian's libopenvdb into the sparse grid, behind a C function.  The one
 * C++ translation unit of the library; no exception leaves it. */
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <openvdb/openvdb.h>

#include "voxel_file.h"

namespace {

VoxelGrid *vdb_fail(int *r_status, int status, char *err, size_t errlen, const std::string &msg)
{
  std::snprintf(err, errlen, "%s", msg.c_str());
  *r_status = status;
  return nullptr;
}

/* index space -> object space: scale and translation only, else "" with why set. */
bool vdb_scale_translate(const openvdb::math::Transform &xf, double scale[3], double trans[3],
                         std::string &why)
{
  if (!xf.isLinear()) {
    why = "its transform is not linear (frustum)";
    return false;
  }
  const openvdb::Mat4d m = xf.baseMap()->getAffineMap()->getMat4();
  for (int i = 0; i < 3; i++)
    for (int j = 0; j < 3; j++)
      if (i != j && m(i, j) != 0.0) {
        why = "its transform rotates or shears (only scale and translation are read)";
        return false;
      }
  for (int k = 0; k < 3; k++) scale[k] = m(k, k), trans[k] = m(3, k); /* row vectors: p M */
  return true;
}

template<typename GridT, int CH>
int vdb_fill(const GridT &grid, const openvdb::CoordBBox &bb, VoxelGrid *g, int at[3])
{
  auto acc = grid.getConstAccessor();
  const int B = VOXEL_BRICK;
  std::vector<float> buf((size_t)B * B * B * CH);
  for (int bz = 0; bz < g->bres[2]; bz++)
    for (int by = 0; by < g->bres[1]; by++)
      for (int bx = 0; bx < g->bres[0]; bx++) {
        for (int v = 0; v < B * B * B; v++) {
          const int x = bx * B + v % B, y = by * B + (v / B) % B, z = bz * B + v / (B * B);
          const openvdb::Coord c(bb.min().x() + std::min(x, g->res[0] - 1),
                                 bb.min().y() + std::min(y, g->res[1] - 1),
                                 bb.min().z() + std::min(z, g->res[2] - 1));
          const auto val = acc.getValue(c);
          if constexpr (CH == 1) buf[v] = val;
          else for (int k = 0; k < 3; k++) buf[(size_t)v * 3 + k] = val[k];
        }
        int v;
        const int st = voxel_grid_put_brick(g, bx, by, bz, buf.data(), &v);
        if (st == VOXEL_NONFINITE)
          at[0] = bx * B + v % B, at[1] = by * B + (v / B) % B, at[2] = bz * B + v / (B * B);
        if (st != VOXEL_OK) return st;
      }
  return VOXEL_OK;
}

VoxelGrid *vdb_read(const char *path, const char *name, size_t max_bytes, int *r_status,
                    char *err, size_t errlen)
{
  const std::string where = std::string("file '") + path + "'";
  if (FILE *f = std::fopen(path, "rb")) std::fclose(f);
  else return vdb_fail(r_status, VOXEL_FILE_IO, err, errlen, where + ": cannot open (" +
                       std::strerror(errno) + ")");
  openvdb::initialize();
  openvdb::io::File file(path);
  file.open(false);
  if (!file.hasGrid(name)) {
    std::string names;
    for (auto it = file.beginName(); it != file.endName(); ++it) names += (names.empty() ? "" : ", ") + *it;
    file.close();
    return vdb_fail(r_status, VOXEL_FILE_ARGUMENT, err, errlen,
                    where + ": no such grid (it holds: " + (names.empty() ? "none" : names) + ")");
  }
  openvdb::GridBase::Ptr base = file.readGrid(name);
  file.close();
  const bool is_float = base->isType<openvdb::FloatGrid>(), is_vec = base->isType<openvdb::Vec3SGrid>();
  if (!is_float && !is_vec)
    return vdb_fail(r_status, VOXEL_FILE_ARGUMENT, err, errlen, where + ": wrong type (" +
                    base->valueType() + "; a float or vec3s grid is read)");
  const openvdb::CoordBBox bb = base->evalActiveVoxelBoundingBox();
  double scale[3], trans[3];
  std::string why;
  if (bb.empty()) why = "the grid has no active voxel";
  else if (!vdb_scale_translate(base->transform(), scale, trans, why)) {}
  const openvdb::Coord dim = bb.empty() ? openvdb::Coord(1) : bb.dim();
  if (why.empty() && (dim.x() > VOXEL_MAX_RES || dim.y() > VOXEL_MAX_RES || dim.z() > VOXEL_MAX_RES))
    why = "its active voxels span more than 4096 along an axis";
  if (!why.empty()) return vdb_fail(r_status, VOXEL_FILE_ARGUMENT, err, errlen, where + ": " + why);
  const int res[3] = {dim.x(), dim.y(), dim.z()};
  int st, at[3] = {0, 0, 0};
  VoxelGrid *g = voxel_grid_new(res, is_vec ? 3 : 1, max_bytes, &st);
  if (g) st = is_vec ? vdb_fill<openvdb::Vec3SGrid, 3>(*openvdb::gridPtrCast<openvdb::Vec3SGrid>(base), bb, g, at)
                     : vdb_fill<openvdb::FloatGrid, 1>(*openvdb::gridPtrCast<openvdb::FloatGrid>(base), bb, g, at);
  if (st != VOXEL_OK) {
    voxel_grid_free(g);
    char buf[160];
    std::snprintf(buf, sizeof(buf), ": voxel (%d, %d, %d) is not finite", bb.min().x() + at[0],
                  bb.min().y() + at[1], bb.min().z() + at[2]);
    return vdb_fail(r_status, st == VOXEL_NONFINITE ? VOXEL_FILE_ARGUMENT : VOXEL_FILE_NOMEM, err, errlen,
                    where + (st == VOXEL_NONFINITE ? std::string(buf)
                             : st == VOXEL_BUDGET ? ": the grid needs more memory than voxel_max_mb"
                                                  : ": out of memory"));
  }
  /* texture -1..1 = the voxels' corners: index bb.min - 0.5 .. bb.max + 0.5 (VDB voxels are
   * centred at their integer index) */
  for (int k = 0; k < 3; k++) {
    const double centre = 0.5 * (bb.min()[k] + bb.max()[k]);
    for (int j = 0; j < 4; j++) g->box[k][j] = 0.0f;
    g->box[k][k] = (float)(scale[k] * 0.5 * res[k]);
    g->box[k][3] = (float)(scale[k] * centre + trans[k]);
  }
  return g;
}

}  // namespace

extern "C" VoxelGrid *voxel_read_vdb(const char *path, const char *grid, size_t max_bytes,
                                     int *r_status, char *err, size_t errlen)
{
  try {
    return vdb_read(path, grid, max_bytes, r_status, err, errlen);
  }
  catch (const std::exception &e) {
    return vdb_fail(r_status, VOXEL_FILE_IO, err, errlen, std::string("file '") + path +
                    "': cannot read as OpenVDB (truncated or not a .vdb file: " + e.what() + ")");
  }
  catch (...) {
    return vdb_fail(r_status, VOXEL_FILE_IO, err, errlen, std::string("file '") + path +
                    "': cannot read as OpenVDB");
  }
}
