/* SPDX-License-Identifier: GPL-2.0-or-later
 * biclouds_vdb_write: writes a test .vdb file from a simple description, so
 * the tests can make OpenVDB grids (Blender 3.4's Python cannot write them).
 *
 *   biclouds_vdb_write OUT.vdb NAME float|vec3|int NX NY NZ [options]
 *     --values FILE    NX*NY*NZ float32 (vec3: 3 per voxel), x fastest; default all 1
 *     --origin I J K   index of the first voxel (default 0 0 0)
 *     --voxel-size S   uniform voxel size (default 1)
 *     --translate X Y Z  the transform's translation (default 0 0 0)
 *     --rotate         rotate the transform 30 degrees about z (an unsupported transform)
 *     --background B   the background; voxels equal to it stay inactive (default 0)
 * Voxel (i, j, k) of the values goes to index origin + (i, j, k). */
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <openvdb/openvdb.h>

namespace {

int usage()
{
  std::fprintf(stderr, "usage: biclouds_vdb_write OUT.vdb NAME float|vec3|int NX NY NZ "
                       "[--values F] [--origin I J K] [--voxel-size S] [--translate X Y Z] "
                       "[--rotate] [--background B]\n");
  return 2;
}

template<typename GridT, typename SetFn>
void fill(GridT &grid, const int n[3], const int org[3], SetFn set)
{
  auto acc = grid.getAccessor();
  for (int k = 0; k < n[2]; k++)
    for (int j = 0; j < n[1]; j++)
      for (int i = 0; i < n[0]; i++) set(acc, openvdb::Coord(org[0] + i, org[1] + j, org[2] + k),
                                         ((size_t)k * n[1] + j) * n[0] + i);
}

}  // namespace

int main(int argc, char **argv)
{
  if (argc < 7) return usage();
  const std::string out = argv[1], name = argv[2], type = argv[3];
  const int n[3] = {std::atoi(argv[4]), std::atoi(argv[5]), std::atoi(argv[6])};
  int org[3] = {0, 0, 0}, rotate = 0;
  double vs = 1.0, tr[3] = {0, 0, 0}, bg = 0.0;
  const char *values = nullptr;
  for (int a = 7; a < argc; a++) {
    const std::string o = argv[a];
    if (o == "--values" && a + 1 < argc) values = argv[++a];
    else if (o == "--origin" && a + 3 < argc) for (int k = 0; k < 3; k++) org[k] = std::atoi(argv[++a]);
    else if (o == "--voxel-size" && a + 1 < argc) vs = std::atof(argv[++a]);
    else if (o == "--translate" && a + 3 < argc) for (int k = 0; k < 3; k++) tr[k] = std::atof(argv[++a]);
    else if (o == "--rotate") rotate = 1;
    else if (o == "--background" && a + 1 < argc) bg = std::atof(argv[++a]);
    else return usage();
  }
  const int ch = type == "vec3" ? 3 : 1;
  const size_t count = (size_t)n[0] * n[1] * n[2] * ch;
  std::vector<float> v(count, 1.0f);
  if (values) {
    FILE *f = std::fopen(values, "rb");
    if (!f || std::fread(v.data(), sizeof(float), count, f) != count) {
      std::fprintf(stderr, "biclouds_vdb_write: cannot read %zu floats from %s\n", count, values);
      return 1;
    }
    std::fclose(f);
  }
  openvdb::initialize();
  openvdb::math::Transform::Ptr xf = openvdb::math::Transform::createLinearTransform(vs);
  if (rotate) xf->preRotate(0.5235987755982988, openvdb::math::Z_AXIS);
  xf->postTranslate(openvdb::Vec3d(tr[0], tr[1], tr[2]));
  openvdb::GridPtrVec grids;
  if (type == "float") {
    auto g = openvdb::FloatGrid::create((float)bg);
    fill(*g, n, org, [&](auto &acc, const openvdb::Coord &c, size_t i) {
      if (v[i] != (float)bg || v[i] != v[i]) acc.setValue(c, v[i]);
    });
    grids.push_back(g);
  }
  else if (type == "vec3") {
    auto g = openvdb::Vec3SGrid::create(openvdb::Vec3s((float)bg));
    fill(*g, n, org, [&](auto &acc, const openvdb::Coord &c, size_t i) {
      acc.setValue(c, openvdb::Vec3s(v[3 * i], v[3 * i + 1], v[3 * i + 2]));
    });
    grids.push_back(g);
  }
  else if (type == "int") {
    auto g = openvdb::Int32Grid::create((int)bg);
    fill(*g, n, org, [&](auto &acc, const openvdb::Coord &c, size_t i) { acc.setValue(c, (int)v[i]); });
    grids.push_back(g);
  }
  else return usage();
  grids[0]->setName(name);
  grids[0]->setTransform(xf);
  openvdb::io::File(out).write(grids);
  return 0;
}
