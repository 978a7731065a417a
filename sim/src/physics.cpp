#include "physics.hpp"

#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include "shapes.hpp"

namespace chessarm::sim {
namespace {

// Collision groups: the ground, pieces and fingers collide with each other (fingers not with
// fingers); the palm collides with nothing (it is only the fingers' anchor, far above any
// piece).
constexpr int kGroupGround = 1, kGroupPiece = 2, kGroupFinger = 4;
// Collision margin [m]: Bullet's default 4 cm is a whole piece. Small, because the polyhedral
// contact clipping below works on the hulls without it.
constexpr btScalar kMargin = 0.0001;
constexpr int kPrismSides = 24;  // a piece's cylinders as 24-sided prisms
// A free jaw travels at the servo's speed (jaw_speed_m_s), slowing down over the last
// jaw_speed_m_s / kJawGain of its travel.
constexpr double kJawGain = 50.0;  // [1/s]
// A piece slower than these (for gDeactivationTime, Bullet's 2 s) falls asleep: Bullet stops
// simulating it until something touches it [m/s, rad/s]. A piece put down at rest sleeps
// after its first still step (set_piece_pose); one added standing starts asleep (add_piece).
constexpr btScalar kSleepLinear = 0.002, kSleepAngular = 0.02;
// A finger within this of a piece touches it [m].
constexpr double kTouchDistance = 0.0005;

btTransform to_bt(const Eigen::Isometry3d& X) {
  const Eigen::Matrix3d R = X.linear();
  btMatrix3x3 b(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2));
  return btTransform(b, btVector3(X.translation().x(), X.translation().y(), X.translation().z()));
}

Eigen::Isometry3d from_bt(const btTransform& t) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  const btMatrix3x3& b = t.getBasis();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) X.linear()(r, c) = b[r][c];
  X.translation() = Eigen::Vector3d(t.getOrigin().x(), t.getOrigin().y(), t.getOrigin().z());
  return X;
}

// A piece type's shape: the compound of its cylinders with the principal-axis frame at the
// body origin, and the base-centre frame in that body frame.
struct PieceShape {
  std::unique_ptr<btCompoundShape> compound;
  std::vector<std::unique_ptr<btConvexHullShape>> parts;
  btTransform body_from_base;  // base-centre frame -> principal (body) frame
  btVector3 inertia{0, 0, 0};
  btScalar mass = 0;
};

// A cylinder as a convex prism with polyhedral features, so that a flat finger pad or the
// board touches it in a clipped face or edge contact (several points: a line contact resists
// the piece turning about the jaw axis) instead of GJK's single point. The prism's faces are
// tangent-equivalent to the cylinder at the grasp: vertices on the circle of equal area.
std::unique_ptr<btConvexHullShape> make_prism(double r, double h) {
  auto hull = std::make_unique<btConvexHullShape>();
  const double rv =
      r * std::sqrt(2.0 * SIMD_PI / (kPrismSides * std::sin(2.0 * SIMD_PI / kPrismSides)));
  for (int end = 0; end < 2; ++end) {
    for (int k = 0; k < kPrismSides; ++k) {
      // Half a side turned: a face (not an edge) toward +-x and +-y, where the fingers close on
      // a piece standing at yaw 0 or pi (an edge against a finger gives a tilted normal).
      const double a = 2.0 * SIMD_PI * (k + 0.5) / kPrismSides;
      hull->addPoint(btVector3(rv * std::cos(a), rv * std::sin(a), end == 0 ? -0.5 * h : 0.5 * h),
                     false);
    }
  }
  // The margin first: the cached bounding box is computed with the margin of that moment
  // (Bullet's default 4 cm made every piece's box 10 cm wide).
  hull->setMargin(kMargin);
  hull->recalcLocalAabb();
  hull->initializePolyhedralFeatures();
  return hull;
}

PieceShape make_piece_shape(const board::PieceDimensions& d, double mass, double base_fraction) {
  PieceShape s;
  const auto parts = piece_parts(d);
  btCompoundShape raw(false);
  std::vector<btScalar> masses;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const CylinderPart& p = parts[i];
    const double h = p.z1_m - p.z0_m;
    auto c = make_prism(p.radius_m, h);
    btTransform t;
    t.setIdentity();
    t.setOrigin(btVector3(0, 0, p.z0_m + 0.5 * h));
    raw.addChildShape(t, c.get());
    masses.push_back(static_cast<btScalar>(mass * (i == 0 ? base_fraction : 1.0 - base_fraction)));
    s.parts.push_back(std::move(c));
  }
  btTransform principal;
  btVector3 inertia;
  raw.calculatePrincipalAxisTransform(masses.data(), principal, inertia);
  s.compound = std::make_unique<btCompoundShape>(false);
  for (int i = 0; i < raw.getNumChildShapes(); ++i) {
    s.compound->addChildShape(principal.inverse() * raw.getChildTransform(i), raw.getChildShape(i));
  }
  s.compound->setMargin(kMargin);
  s.body_from_base = principal.inverse();
  s.inertia = inertia;
  s.mass = static_cast<btScalar>(mass);
  return s;
}

struct Materials {
  btScalar piece_friction, ground_friction, finger_friction, ground_rolling, restitution_each;
};

Materials materials(const PhysicsConfig& c) {
  const double fp = std::sqrt(c.friction_piece);
  return {fp, c.friction_felt / fp, c.friction_finger / fp, c.rolling_friction / fp,
          std::sqrt(c.restitution)};
}

// The jaws' mimic linkage (ar4.md §4: jaw 2 mimics jaw 1): the fingers' mean position along
// the jaw axis stays on the tool axis, rigidly; only the opening is free (and force-limited).
// One constraint row on the two fingers: (v0 + v1) . a0 = 2 v_palm . a0 + Baumgarte term,
// a0 finger 0's slide axis (finger 1 slides along -a0).
class MimicConstraint : public btTypedConstraint {
 public:
  MimicConstraint(btRigidBody& f0, btRigidBody& f1, const btRigidBody& palm,
                  const btSliderConstraint& s0, const btSliderConstraint& s1)
      : btTypedConstraint(D6_CONSTRAINT_TYPE, f0, f1), palm_(palm), s0_(s0), s1_(s1) {}
  void getInfo1(btConstraintInfo1* info) override {
    info->m_numConstraintRows = 1;
    info->nub = 0;
  }
  void getInfo2(btConstraintInfo2* info) override {
    const btVector3 a0 = s0_.getCalculatedTransformA().getBasis().getColumn(0);
    for (int k = 0; k < 3; ++k) {
      info->m_J1linearAxis[k] = a0[k];
      info->m_J2linearAxis[k] = a0[k];
    }
    const double error = s1_.getLinearPos() - s0_.getLinearPos();
    info->m_constraintError[0] =
        2 * palm_.getLinearVelocity().dot(a0) + info->fps * info->erp * error;
  }
  void setParam(int, btScalar, int) override {}
  btScalar getParam(int, int) const override { return 0; }

 private:
  const btRigidBody& palm_;
  const btSliderConstraint& s0_;
  const btSliderConstraint& s1_;
};

// Bounding boxes grown by 2 mm (more than a contact's breaking distance, Bullet's
// gContactBreakingThreshold 0.02 x a piece's ~4 cm motion disc = 0.8 mm) instead of Bullet's
// 2 cm: with 2 cm every piece's box overlapped its neighbours' 4 cm away, so the whole board
// was one simulation island, kept awake by the held piece, and every neighbour pair went
// through the narrow phase each step. Boxes also cover the step's start pose (Bullet's own
// rule for moving bodies).
class DynamicsWorld : public btDiscreteDynamicsWorld {
 public:
  using btDiscreteDynamicsWorld::btDiscreteDynamicsWorld;
  void updateAabbs() override {
    const btVector3 pad(kAabbPad, kAabbPad, kAabbPad);
    for (int i = 0; i < m_collisionObjects.size(); ++i) {
      btCollisionObject* o = m_collisionObjects[i];
      if (!o->isActive() && !o->isStaticOrKinematicObject() && !m_forceUpdateAllAabbs) continue;
      btVector3 lo, hi;
      o->getCollisionShape()->getAabb(o->getWorldTransform(), lo, hi);
      if (o->getInternalType() == btCollisionObject::CO_RIGID_BODY &&
          !o->isStaticOrKinematicObject()) {
        btVector3 lo0, hi0;
        o->getCollisionShape()->getAabb(o->getInterpolationWorldTransform(), lo0, hi0);
        lo.setMin(lo0);
        hi.setMax(hi0);
      }
      m_broadphasePairCache->setAabb(o->getBroadphaseHandle(), lo - pad, hi + pad, m_dispatcher1);
    }
  }

 private:
  static constexpr btScalar kAabbPad = 0.002;
};

}  // namespace

struct Physics::Impl {
  PhysicsConfig cfg;
  btDefaultCollisionConfiguration collision_config;
  btCollisionDispatcher dispatcher{&collision_config};
  // Sweep and prune on the exact bounding boxes: the dynamic tree's 5 cm box margin made every
  // piece overlap its neighbours, so the whole board was one simulation island (kept awake
  // by the held piece) and every neighbour pair went through the narrow phase each step.
  bt32BitAxisSweep3 broadphase{btVector3(-3, -3, -3), btVector3(3, 3, 3), 1024};
  btSequentialImpulseConstraintSolver solver;
  DynamicsWorld world{&dispatcher, &broadphase, &solver, &collision_config};
  btBoxShape ground_shape{btVector3(2.0, 2.0, 0.05)};
  std::unique_ptr<btRigidBody> ground;
  std::array<PieceShape, 6> shapes;
  struct Piece {
    int type = 0;
    std::unique_ptr<btRigidBody> body;
  };
  std::map<int, Piece> pieces;  // ordered: the same iteration order every run
  int next_id = 0;
  // Gripper.
  btSphereShape palm_shape{0.005};
  btBoxShape finger_shape{btVector3(0.006, 0.003, 0.0375)};
  std::unique_ptr<btRigidBody> palm;
  std::array<std::unique_ptr<btRigidBody>, 2> fingers;
  std::array<std::unique_ptr<btSliderConstraint>, 2> sliders;
  std::unique_ptr<MimicConstraint> mimic;
  Eigen::Isometry3d X_BG = Eigen::Isometry3d::Identity();
  double opening_cmd = 0.0;
  double grip_scale = 1.0;
  Grip last_grip;
  std::array<bool, 2> finger_touches{false, false};  // a finger touched a piece last step

  std::unique_ptr<btRigidBody> make_body(btScalar mass, btCollisionShape* shape,
                                         const btTransform& t, const btVector3& inertia) {
    btRigidBody::btRigidBodyConstructionInfo info(mass, nullptr, shape, inertia);
    info.m_startWorldTransform = t;
    auto b = std::make_unique<btRigidBody>(info);
    b->setWorldTransform(t);
    b->setInterpolationWorldTransform(t);
    return b;
  }

  // Whether `body` penetrates any body but the ground.
  bool overlaps_another(btRigidBody& body) {
    struct Overlap : btCollisionWorld::ContactResultCallback {
      const btCollisionObject* ground = nullptr;
      bool found = false;
      btScalar addSingleResult(btManifoldPoint& pt, const btCollisionObjectWrapper* a, int, int,
                               const btCollisionObjectWrapper* b, int, int) override {
        if (a->getCollisionObject() != ground && b->getCollisionObject() != ground &&
            pt.getDistance() < 0) {
          found = true;
        }
        return 0;
      }
    } cb;
    cb.ground = ground.get();
    world.contactTest(&body, cb);
    return cb.found;
  }

  int finger_index(const btCollisionObject* o) const {
    for (int i = 0; i < 2; ++i)
      if (fingers[static_cast<std::size_t>(i)].get() == o) return i;
    return -1;
  }
  int piece_id(const btCollisionObject* o) const {
    const int id = o->getUserIndex();
    return pieces.count(id) && pieces.at(id).body.get() == o ? id : -1;
  }

  // Finger i's slider frame in G: its x axis along +y_G (i = 0) or -y_G (i = 1).
  btTransform slider_frame_in_palm(int i) const {
    btTransform t;
    t.setIdentity();
    t.getBasis().setEulerZYX(0, 0, i == 0 ? SIMD_HALF_PI : -SIMD_HALF_PI);
    t.setOrigin(btVector3(0, 0, -0.5 * cfg.fingers.length_m));
    return t;
  }
  btTransform finger_in_palm(int i, double opening) const {
    btTransform t;
    t.setIdentity();
    const double side = i == 0 ? 1.0 : -1.0;
    t.setOrigin(btVector3(0, side * (0.5 * opening + 0.5 * cfg.fingers.thickness_m),
                          -0.5 * cfg.fingers.length_m));
    return t;
  }

  void create_gripper(const Eigen::Isometry3d& X) {
    const btTransform tG = to_bt(X);
    palm = make_body(0, &palm_shape, tG, btVector3(0, 0, 0));
    palm->setCollisionFlags(palm->getCollisionFlags() | btCollisionObject::CF_KINEMATIC_OBJECT);
    palm->setActivationState(DISABLE_DEACTIVATION);
    world.addRigidBody(palm.get(), 0, 0);
    const FingerGeometry& f = cfg.fingers;
    finger_shape = btBoxShape(btVector3(0.5 * f.width_m, 0.5 * f.thickness_m, 0.5 * f.length_m));
    finger_shape.setMargin(kMargin);
    finger_shape.initializePolyhedralFeatures();
    btVector3 inertia;
    finger_shape.calculateLocalInertia(cfg.finger_mass_kg, inertia);
    for (int i = 0; i < 2; ++i) {
      const auto k = static_cast<std::size_t>(i);
      fingers[k] = make_body(cfg.finger_mass_kg, &finger_shape, tG * finger_in_palm(i, opening_cmd),
                             inertia);
      fingers[k]->setFriction(materials(cfg).finger_friction);
      fingers[k]->setRestitution(materials(cfg).restitution_each);
      fingers[k]->setActivationState(DISABLE_DEACTIVATION);
      // Static friction at the pads: Bullet's friction rows are velocity constraints, so the
      // residual the iterative solver leaves on them each step (the squeeze's large normal
      // impulses couple into a held piece's slide along x_G and its turn about y_G and z_G)
      // integrates into a steady creep of the piece in the jaws (0.1-1 mm/s). A friction
      // anchor keeps a contact's point pair while its friction stays inside the Coulomb cone
      // and pulls the bodies back to it (m_frictionERP): the contact sticks as a real pad
      // does, and slides once the friction needed exceeds mu times the squeeze
      // (docs/sim_physics.md "What is simulated", Grip).
      fingers[k]->setCollisionFlags(fingers[k]->getCollisionFlags() |
                                    btCollisionObject::CF_HAS_FRICTION_ANCHOR);
      world.addRigidBody(fingers[k].get(), kGroupFinger, kGroupGround | kGroupPiece);
      // Frame in the finger: the same orientation as the palm's slider frame.
      btTransform in_finger;
      in_finger.setIdentity();
      in_finger.setBasis(slider_frame_in_palm(i).getBasis());
      sliders[k] = std::make_unique<btSliderConstraint>(*palm, *fingers[k], slider_frame_in_palm(i),
                                                        in_finger, true);
      sliders[k]->setLowerLinLimit(0.5 * f.thickness_m);
      sliders[k]->setUpperLinLimit(0.5 * (f.max_opening_m + f.thickness_m));
      sliders[k]->setLowerAngLimit(0);
      sliders[k]->setUpperAngLimit(0);
      sliders[k]->setPoweredLinMotor(true);
      world.addConstraint(sliders[k].get(), true);
    }
    mimic = std::make_unique<MimicConstraint>(*fingers[0], *fingers[1], *palm, *sliders[0],
                                              *sliders[1]);
    world.addConstraint(mimic.get(), true);
    X_BG = X;
  }

  // The servo: free fingers travel to the commanded opening under a velocity motor; a finger
  // on a piece presses with the servo's force, rising with the position error up to the force
  // limit (a constant force on a contact is what Bullet's solver holds exactly; a velocity
  // motor against a contact only reaches its force limit after many iterations).
  void drive_fingers() {
    if (!palm) return;
    const double target = 0.5 * (opening_cmd + cfg.fingers.thickness_m);
    for (auto& s : sliders)
      s->calculateTransforms(palm->getWorldTransform(), s->getRigidBodyB().getWorldTransform());
    for (std::size_t i = 0; i < 2; ++i) {
      btSliderConstraint* s = sliders[i].get();
      const double e = target - s->getLinearPos();
      const btVector3 axis = s->getCalculatedTransformA().getBasis().getColumn(0);
      if (finger_touches[i] && e < 0) {
        s->setPoweredLinMotor(false);
        const double f =
            cfg.grip_force_n * grip_scale * std::clamp(-e / cfg.grip_saturation_m, 0.0, 1.0);
        fingers[i]->applyCentralForce(-f * axis);
        continue;
      }
      s->setPoweredLinMotor(true);
      s->setTargetLinMotorVelocity(std::clamp(kJawGain * e, -cfg.jaw_speed_m_s, cfg.jaw_speed_m_s));
      s->setMaxLinMotorForce(cfg.grip_force_n * grip_scale);
    }
  }

  Grip measure_grip() {
    finger_touches = {false, false};
    std::map<int, std::array<bool, 2>> touched;
    std::map<int, double> force;
    const double dt = cfg.step_s;
    const int n = dispatcher.getNumManifolds();
    for (int m = 0; m < n; ++m) {
      const btPersistentManifold* man = dispatcher.getManifoldByIndexInternal(m);
      int fi = finger_index(man->getBody0());
      int pid = piece_id(man->getBody1());
      if (fi < 0) {
        fi = finger_index(man->getBody1());
        pid = piece_id(man->getBody0());
      }
      if (fi < 0 || pid < 0) continue;
      for (int c = 0; c < man->getNumContacts(); ++c) {
        const btManifoldPoint& pt = man->getContactPoint(c);
        if (pt.getDistance() > kTouchDistance) continue;
        touched[pid][static_cast<std::size_t>(fi)] = true;
        finger_touches[static_cast<std::size_t>(fi)] = true;
        force[pid] += pt.getAppliedImpulse() / dt;
      }
    }
    Grip g;
    for (const auto& [id, t] : touched) {
      const bool both = t[0] && t[1];
      if (g.piece < 0 || (both && !g.both)) {
        g.piece = id;
        g.both = both;
        g.normal_force_n = force[id];
      }
    }
    return g;
  }
};

Physics::Physics(const PhysicsConfig& config, const board::BoardGeometry& geometry,
                 const Eigen::Vector3d& gravity_B)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.cfg = config;
  m.opening_cmd = config.fingers.max_opening_m;
  m.world.setGravity(btVector3(gravity_B.x(), gravity_B.y(), gravity_B.z()));
  m.world.getSolverInfo().m_numIterations = config.solver_iterations;
  // Deterministic: no random order in the solver, no split impulse randomness.
  m.world.getSolverInfo().m_solverMode &= ~SOLVER_RANDMIZE_ORDER;
  // Friction in both tangent directions: with Bullet's default single direction (along the
  // sliding velocity, or an arbitrary tangent at rest) a finger holding a piece still has no
  // friction along the tool axis and the piece slides out of the grip.
  m.world.getSolverInfo().m_solverMode |= SOLVER_USE_2_FRICTION_DIRECTIONS;
  m.ground_shape.setMargin(kMargin);
  m.ground_shape.initializePolyhedralFeatures();
  btTransform tg;
  tg.setIdentity();
  tg.setOrigin(btVector3(0.2, 0.2, -0.05));
  m.ground = m.make_body(0, &m.ground_shape, tg, btVector3(0, 0, 0));
  const Materials mat = materials(config);
  m.ground->setFriction(mat.ground_friction);
  m.ground->setRestitution(mat.restitution_each);
  m.ground->setRollingFriction(mat.ground_rolling);
  m.ground->setSpinningFriction(mat.ground_rolling);
  m.world.addRigidBody(m.ground.get(), kGroupGround, kGroupPiece | kGroupFinger);
  for (int t = 0; t < 6; ++t) {
    m.shapes[static_cast<std::size_t>(t)] = make_piece_shape(
        geometry.piece(static_cast<board::PieceType>(t)),
        config.piece_mass_kg[static_cast<std::size_t>(t)], config.base_mass_fraction);
  }
}

Physics::~Physics() {
  Impl& m = *impl_;
  if (m.mimic) m.world.removeConstraint(m.mimic.get());
  for (auto& s : m.sliders)
    if (s) m.world.removeConstraint(s.get());
  for (auto& f : m.fingers)
    if (f) m.world.removeRigidBody(f.get());
  if (m.palm) m.world.removeRigidBody(m.palm.get());
  for (auto& [id, p] : m.pieces) m.world.removeRigidBody(p.body.get());
  m.world.removeRigidBody(m.ground.get());
}

int Physics::add_piece(board::PieceType type, const Eigen::Isometry3d& X_B) {
  Impl& m = *impl_;
  const int t = static_cast<int>(type);
  PieceShape& s = m.shapes[static_cast<std::size_t>(t)];
  auto body =
      m.make_body(s.mass, s.compound.get(), to_bt(X_B) * s.body_from_base.inverse(), s.inertia);
  // Bullet combines friction and restitution by product, rolling friction as
  // r0 f1 + r1 f0: a piece carries sqrt(friction_piece), the ground and the fingers their
  // coefficient divided by it, so every pair gets its configured value (materials()).
  const Materials mat = materials(m.cfg);
  body->setFriction(mat.piece_friction);
  body->setRestitution(mat.restitution_each);
  body->setRollingFriction(0);
  body->setSpinningFriction(0);
  body->setSleepingThresholds(kSleepLinear, kSleepAngular);
  body->setUserIndex(m.next_id);
  m.world.addRigidBody(body.get(), kGroupPiece, kGroupGround | kGroupPiece | kGroupFinger);
  // Standing on the surface at rest and clear of every other body: asleep from the start (a
  // finger or a piece touching it wakes it), instead of simulated for Bullet's 2 s of watching
  // it stand still. One put down inside another stays awake and is pushed out.
  if (X_B.linear()(2, 2) > 0.9999 && std::abs(X_B.translation().z()) < 1e-6 &&
      !m.overlaps_another(*body)) {
    body->setActivationState(ISLAND_SLEEPING);
  }
  m.pieces[m.next_id] = {t, std::move(body)};
  return m.next_id++;
}

void Physics::remove_piece(int id) {
  Impl& m = *impl_;
  auto it = m.pieces.find(id);
  if (it == m.pieces.end()) return;
  m.world.removeRigidBody(it->second.body.get());
  m.pieces.erase(it);
}

void Physics::set_piece_pose(int id, const Eigen::Isometry3d& X_B) {
  Impl& m = *impl_;
  btRigidBody& b = *m.pieces.at(id).body;
  const btTransform t =
      to_bt(X_B) *
      m.shapes[static_cast<std::size_t>(m.pieces.at(id).type)].body_from_base.inverse();
  b.setWorldTransform(t);
  b.setInterpolationWorldTransform(t);
  b.setLinearVelocity(btVector3(0, 0, 0));
  b.setAngularVelocity(btVector3(0, 0, 0));
  b.clearForces();
  b.activate(true);
  b.setDeactivationTime(gDeactivationTime);
  // Contacts cached for the old pose would push the piece on the next step.
  m.world.getBroadphase()->getOverlappingPairCache()->cleanProxyFromPairs(b.getBroadphaseHandle(),
                                                                          m.world.getDispatcher());
}

void Physics::push_piece(int id, const Eigen::Vector3d& dv_B, const Eigen::Vector3d& p_B) {
  btRigidBody& b = *impl_->pieces.at(id).body;
  const btVector3 rel = btVector3(p_B.x(), p_B.y(), p_B.z()) - b.getCenterOfMassPosition();
  b.activate(true);
  b.applyImpulse(btVector3(dv_B.x(), dv_B.y(), dv_B.z()) / b.getInvMass(), rel);
}

Eigen::Isometry3d Physics::piece_pose(int id) const {
  const Impl::Piece& p = impl_->pieces.at(id);
  return from_bt(p.body->getWorldTransform() *
                 impl_->shapes[static_cast<std::size_t>(p.type)].body_from_base);
}

double Physics::piece_speed(int id) const {
  return impl_->pieces.at(id).body->getLinearVelocity().length();
}

void Physics::set_tool(const Eigen::Isometry3d& X_BG) {
  Impl& m = *impl_;
  if (!m.palm) {
    m.create_gripper(X_BG);
    return;
  }
  m.X_BG = X_BG;
  m.palm->setWorldTransform(to_bt(X_BG));
}

bool Physics::has_tool() const { return impl_->palm != nullptr; }
const Eigen::Isometry3d& Physics::tool() const { return impl_->X_BG; }

Eigen::Isometry3d Physics::finger_tool() const {
  const Impl& m = *impl_;
  if (!m.palm) return m.X_BG;
  const Eigen::Isometry3d a = from_bt(m.fingers[0]->getWorldTransform());
  const Eigen::Isometry3d b = from_bt(m.fingers[1]->getWorldTransform());
  Eigen::Isometry3d X = a;
  X.translation() = 0.5 * (a.translation() + b.translation());
  // A finger's centre is half its length above the tool frame's origin (finger_in_palm).
  X.translation() += X.linear() * Eigen::Vector3d(0, 0, 0.5 * m.cfg.fingers.length_m);
  return X;
}

void Physics::set_opening(double opening_m) {
  impl_->opening_cmd = std::clamp(opening_m, 0.0, impl_->cfg.fingers.max_opening_m);
}

double Physics::opening() const {
  const Impl& m = *impl_;
  if (!m.palm) return m.opening_cmd;
  const Eigen::Isometry3d a = from_bt(m.fingers[0]->getWorldTransform());
  const Eigen::Isometry3d b = from_bt(m.fingers[1]->getWorldTransform());
  const Eigen::Vector3d y_G = m.X_BG.linear().col(1);
  return y_G.dot(a.translation() - b.translation()) - m.cfg.fingers.thickness_m;
}

double Physics::finger_speed() const {
  const Impl& m = *impl_;
  if (!m.palm) return 0.0;
  const btVector3 vp = m.palm->getLinearVelocity();
  return std::max((m.fingers[0]->getLinearVelocity() - vp).length(),
                  (m.fingers[1]->getLinearVelocity() - vp).length());
}

void Physics::set_grip_scale(double scale) { impl_->grip_scale = scale; }

void Physics::step() {
  Impl& m = *impl_;
  m.drive_fingers();
  m.world.stepSimulation(m.cfg.step_s, 0);
  t_ += m.cfg.step_s;
  m.last_grip = m.measure_grip();
}

bool Physics::at_rest() const {
  const Impl& m = *impl_;
  for (const auto& [id, p] : m.pieces) {
    if (p.body->isActive() && p.body->getLinearVelocity().length() > 0.001) return false;
  }
  return finger_speed() < 0.001;
}

int Physics::awake_pieces() const {
  int n = 0;
  for (const auto& [id, p] : impl_->pieces) n += p.body->isActive() ? 1 : 0;
  return n;
}

Physics::Grip Physics::grip() const { return impl_->last_grip; }

std::vector<int> Physics::piece_ids() const {
  std::vector<int> ids;
  for (const auto& [id, p] : impl_->pieces) ids.push_back(id);
  return ids;
}

}  // namespace chessarm::sim
