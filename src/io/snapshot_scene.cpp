#include "io/snapshot_scene.hpp"

namespace sievedem::io {

namespace {

// The four corners of the rectangle [x0, x1] × [z0, z1] at height y, shifted by u, in order round it.
std::vector<double> quad(double x0, double x1, double y, double z0, double z1, const Vec3& u) {
  std::vector<double> c;
  for (const auto& [x, z] : {std::pair{x0, z0}, {x1, z0}, {x1, z1}, {x0, z1}})
    for (const double v : {x + u.x(), y + u.y(), z + u.z()}) c.push_back(v);
  return c;
}

}  // namespace

SnapshotScene snapshot_scene(const Model& model, const Particles& particles, double t, int64_t step) {
  SnapshotScene s;
  s.step = step;
  s.material = particles.material;
  if (model.sieve) {
    const SieveMesh& mesh = *model.sieve;
    const Vec3 u = mesh.motion.displacement(t);
    for (const Vec3& c : mesh.centres()) {
      for (int k = 0; k < 3; ++k) s.bump_position.push_back(c[k] + u[k]);
      s.bump_diameter.push_back(mesh.bump_diameter);
    }
    s.floor_corners = quad(0, mesh.cell_x(), mesh.floor_y, 0, mesh.cell_z(), u);
    return s;
  }
  const PeriodicBox& box = model.box;
  if (!(box.length(0) > 0 && box.length(2) > 0)) return s;
  for (const PlaneWall& w : model.walls)
    if (std::abs(w.normal.y()) == 1.0) {
      s.floor_corners = quad(box.lo.x(), box.hi.x(), w.point.y(), box.lo.z(), box.hi.z(), w.motion.displacement(t));
      break;
    }
  return s;
}

DumpFrame dump_frame(const PeriodicBox& box, int64_t step, const std::vector<int64_t>& id,
                     const std::vector<int>& material, const double* position, const double* velocity,
                     const std::vector<double>& radius) {
  DumpFrame f;
  f.step = step;
  for (int k = 0; k < 3; ++k) {
    f.lo[k] = box.lo[k];
    f.hi[k] = box.hi[k];
    f.periodic[k] = box.periodic[k];
  }
  f.id = &id;
  f.material = &material;
  f.position = position;
  f.velocity = velocity;
  f.radius = &radius;
  return f;
}

}  // namespace sievedem::io
