#include "scene_mesh.hpp"

#include <Eigen/Geometry>
#include <array>
#include <cmath>

#include "palace/sim/object_ids.hpp"

namespace palace::sim::internal {
namespace {

// Paint and patches sit this far above the asphalt so the depth test never confuses them.
constexpr double kDecalHeight_m = 0.002;

class MeshBuilder {
 public:
  void Triangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                double albedo, Material material) {
    Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.norm() < 1e-12) return;
    n.normalize();
    for (const auto* p : {&a, &b, &c}) {
      Vertex v{};
      for (int i = 0; i < 3; ++i) {
        v.position[i] = static_cast<float>((*p)(i));
        v.normal[i] = static_cast<float>(n(i));
      }
      v.albedo = static_cast<float>(albedo);
      v.material = static_cast<float>(static_cast<int>(material));
      v.object_id = static_cast<float>(m_object_id);
      m_vertices.push_back(v);
    }
  }
  // A planar quad a-b-c-d (either winding: no face culling).
  void Quad(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
            const Eigen::Vector3d& d, double albedo, Material material) {
    Triangle(a, b, c, albedo, material);
    Triangle(a, c, d, albedo, material);
  }
  // The object every following triangle belongs to.
  void set_object(int object_id) { m_object_id = object_id; }
  std::vector<Vertex> Take() { return std::move(m_vertices); }

 private:
  std::vector<Vertex> m_vertices;
  int m_object_id = kGroundObject;
};

// A point given in an object's frame: x along its heading, y across (to the right), at D = d.
Eigen::Vector3d LocalPoint(const Eigen::Vector2d& c_ne, double heading_rad, double x_m, double y_m,
                           double d) {
  const Eigen::Vector2d along(std::cos(heading_rad), std::sin(heading_rad));
  const Eigen::Vector2d across(-along.y(), along.x());
  const Eigen::Vector2d p = c_ne + x_m * along + y_m * across;
  return Eigen::Vector3d(p.x(), p.y(), d);
}

// A rectangle's corners, centred at c_ne with the given heading (clockwise from north), length
// along the heading, width across; D of every corner = d.
std::array<Eigen::Vector3d, 4> Footprint(const Eigen::Vector2d& c_ne, double heading_rad,
                                         double length_m, double width_m, double d) {
  const double sx[4] = {-0.5, 0.5, 0.5, -0.5}, sy[4] = {-0.5, -0.5, 0.5, 0.5};
  std::array<Eigen::Vector3d, 4> out;
  for (std::size_t i = 0; i < 4; ++i)
    out[i] = LocalPoint(c_ne, heading_rad, sx[i] * length_m, sy[i] * width_m, d);
  return out;
}

// A box standing on the ground: top and four sides (its bottom is never seen).
void Box(MeshBuilder* m, const Eigen::Vector2d& c_ne, double heading_rad,
         const Eigen::Vector3d& size_m, double albedo) {
  const auto bottom = Footprint(c_ne, heading_rad, size_m.x(), size_m.y(), 0.0);
  const auto top = Footprint(c_ne, heading_rad, size_m.x(), size_m.y(), -size_m.z());
  m->Quad(top[0], top[1], top[2], top[3], albedo, Material::kObject);
  for (std::size_t i = 0; i < 4; ++i) {
    const std::size_t j = (i + 1) % 4;
    m->Quad(bottom[i], bottom[j], top[j], top[i], albedo, Material::kObject);
  }
}

// A car inside its bounding box (length along the heading, width, height): a body up to 55 %
// of the height over the whole footprint, and a cabin with sloped windscreen and rear window
// whose glass is untextured and dark (stereo finds little on it, as on real cars). The roof
// sits at the full height, so the bounding box stays the car's true extent.
void Car(MeshBuilder* m, const BoxSpec& car) {
  const double L = car.size_m.x(), W = car.size_m.y(), H = car.size_m.z();
  const double body_h = 0.55 * H;
  Box(m, car.center_ne_m, car.heading_rad, Eigen::Vector3d(L, W, body_h), car.albedo);
  // Cabin: base from 38 % behind to 22 % ahead of the centre, roof from 30 % behind to 2 % ahead.
  auto at = [&](double x_frac, double y_frac, double d) {
    return LocalPoint(car.center_ne_m, car.heading_rad, x_frac * L, y_frac * W, d);
  };
  const double base_d = -body_h, roof_d = -H;
  const Eigen::Vector3d b_rl = at(-0.38, -0.47, base_d), b_fl = at(0.22, -0.47, base_d);
  const Eigen::Vector3d b_fr = at(0.22, 0.47, base_d), b_rr = at(-0.38, 0.47, base_d);
  const Eigen::Vector3d r_rl = at(-0.30, -0.40, roof_d), r_fl = at(0.02, -0.40, roof_d);
  const Eigen::Vector3d r_fr = at(0.02, 0.40, roof_d), r_rr = at(-0.30, 0.40, roof_d);
  constexpr double kGlassAlbedo = 0.12;
  m->Quad(r_rl, r_fl, r_fr, r_rr, car.albedo, Material::kObject);  // roof
  m->Quad(b_fl, b_fr, r_fr, r_fl, kGlassAlbedo, Material::kFlat);  // windscreen
  m->Quad(b_rl, b_rr, r_rr, r_rl, kGlassAlbedo, Material::kFlat);  // rear window
  m->Quad(b_rl, b_fl, r_fl, r_rl, kGlassAlbedo, Material::kFlat);  // left windows
  m->Quad(b_rr, b_fr, r_fr, r_rr, kGlassAlbedo, Material::kFlat);  // right windows
}

}  // namespace

std::vector<Vertex> BuildSceneMesh(const World& world) {
  MeshBuilder m;
  // Ground: a grid, so that no triangle spans the whole world (clipping stays well
  // conditioned near the camera).
  constexpr int kCells = 32;
  const double n0 = -0.5 * world.ground.size_m.x(), e0 = -0.5 * world.ground.size_m.y();
  const double dn = world.ground.size_m.x() / kCells, de = world.ground.size_m.y() / kCells;
  for (int i = 0; i < kCells; ++i) {
    for (int j = 0; j < kCells; ++j) {
      const Eigen::Vector3d a(n0 + i * dn, e0 + j * de, 0), b(n0 + (i + 1) * dn, e0 + j * de, 0),
          c(n0 + (i + 1) * dn, e0 + (j + 1) * de, 0), d(n0 + i * dn, e0 + (j + 1) * de, 0);
      m.Quad(a, b, c, d, world.ground.albedo, Material::kAsphalt);
    }
  }
  int id = FirstObjectId(world, ObjectKind::kLine);
  for (const auto& line : world.lines) {
    m.set_object(id++);
    const Eigen::Vector2d mid = 0.5 * (line.from_ne_m + line.to_ne_m);
    const Eigen::Vector2d dir = line.to_ne_m - line.from_ne_m;
    const auto q =
        Footprint(mid, std::atan2(dir.y(), dir.x()), dir.norm(), line.width_m, -kDecalHeight_m);
    m.Quad(q[0], q[1], q[2], q[3], line.albedo, Material::kPaint);
  }
  id = FirstObjectId(world, ObjectKind::kLowTexture);
  for (const auto& patch : world.low_texture) {
    m.set_object(id++);
    const auto q = Footprint(patch.center_ne_m, patch.heading_rad, patch.size_m.x(),
                             patch.size_m.y(), -kDecalHeight_m);
    m.Quad(q[0], q[1], q[2], q[3], patch.albedo, Material::kFlat);
  }
  id = FirstObjectId(world, ObjectKind::kCurb);
  for (const auto& curb : world.curbs) {
    m.set_object(id++);
    const Eigen::Vector2d dir = curb.to_ne_m - curb.from_ne_m;
    Box(&m, 0.5 * (curb.from_ne_m + curb.to_ne_m), std::atan2(dir.y(), dir.x()),
        Eigen::Vector3d(dir.norm(), curb.width_m, curb.height_m), curb.albedo);
  }
  id = FirstObjectId(world, ObjectKind::kCar);
  for (const auto& car : world.cars) {
    m.set_object(id++);
    Car(&m, car);
  }
  id = FirstObjectId(world, ObjectKind::kBox);
  for (const auto& box : world.boxes) {
    m.set_object(id++);
    Box(&m, box.center_ne_m, box.heading_rad, box.size_m, box.albedo);
  }
  id = FirstObjectId(world, ObjectKind::kRamp);
  for (const auto& ramp : world.ramps) {
    m.set_object(id++);
    // Rises along its heading from D = 0 at the near end to −L tan(slope) at the far end.
    const double rise = ramp.size_m.x() * std::tan(ramp.slope_rad);
    const auto base =
        Footprint(ramp.center_ne_m, ramp.heading_rad, ramp.size_m.x(), ramp.size_m.y(), 0.0);
    // base: 0 near-left, 1 far-left, 2 far-right, 3 near-right (along = +x local).
    const Eigen::Vector3d up(0, 0, -rise);
    m.Quad(base[0], base[1] + up, base[2] + up, base[3], ramp.albedo, Material::kAsphalt);
    m.Quad(base[1], base[2], base[2] + up, base[1] + up, ramp.albedo, Material::kObject);
    m.Triangle(base[0], base[1], base[1] + up, ramp.albedo, Material::kObject);
    m.Triangle(base[3], base[2], base[2] + up, ramp.albedo, Material::kObject);
  }
  return m.Take();
}

}  // namespace palace::sim::internal
