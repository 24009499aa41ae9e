// The benchmark scene of crates/wallwheel-bench (see src/lib.rs for the numbers) in Bullet:
// N box chassis with a btRaycastVehicle each in one btDiscreteDynamicsWorld, flat ground
// (btStaticPlaneShape) or the same hills (btHeightfieldTerrainShape), the same car and controls.
//
//   harness SCENE N STEPS      SCENE: flat | heightfield
// prints "SECONDS FARTHEST_M OK" for the STEPS measured steps after 60 warm-up steps.
//
// Built by benches/run.sh when Debian's libbullet-dev is installed:
//   g++ -O2 -I/usr/include/bullet harness.cpp -lBulletDynamics -lBulletCollision -lLinearMath
#include <btBulletDynamicsCommon.h>
#include <BulletCollision/CollisionShapes/btHeightfieldTerrainShape.h>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

// Mirrors crates/wallwheel-bench/src/lib.rs.
static const double DT = 1.0 / 60.0;
static const int WARMUP = 60;
static const double THROTTLE = 0.5, STEER = 0.3, STEER_TIME = 2.0;
static const double SPACING = 20.0, HILL_HEIGHT = 0.25, HILL_WAVELENGTH = 40.0, CELL = 2.0, MARGIN = 60.0;
// VehicleSettings::bench_box().
static const double MASS = 1500.0, ENGINE_FORCE = 5000.0, WHEEL_RADIUS = 0.33, REST = 0.32;
static const double STIFFNESS = 30000.0, DAMPING = 2800.0;

static int columns(int n) { int c = 1; while (c * c < n) ++c; return c; }
static void start(int i, int n, double* x, double* z) {
    int c = columns(n);
    double half = 0.5 * (c - 1) * SPACING;
    *x = (i % c) * SPACING - half;
    *z = (i / c) * SPACING - half;
}
static double hill(double x, double z) {
    double k = 2.0 * M_PI / HILL_WAVELENGTH;
    return HILL_HEIGHT * std::sin(k * x) * std::cos(k * z);
}

struct Scene {
    btDefaultCollisionConfiguration config;
    btCollisionDispatcher dispatcher{&config};
    btDbvtBroadphase broadphase;
    btSequentialImpulseConstraintSolver solver;
    btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &config};
    std::vector<float> heights;
    std::vector<btRaycastVehicle*> cars;
    btVehicleRaycaster* raycaster = nullptr;
    btBoxShape box_shape{btVector3(0.9, 0.7, 2.25)};
    btCompoundShape chassis_shape;  // the box 0.2 m above the centre of mass, as the bench box
    int n;

    Scene(bool heightfield, int n_) : n(n_) {
        world.setGravity(btVector3(0, -9.81, 0));
        int c = columns(n);
        double size0 = (c - 1) * SPACING + 2.0 * MARGIN;
        int cells = (int)std::ceil(size0 / CELL);
        int v = cells + 1;
        double o = -0.5 * cells * CELL;
        btCollisionShape* shape;
        btTransform t;
        t.setIdentity();
        if (heightfield) {
            heights.resize((size_t)v * v);
            double lo = 1e9, hi = -1e9;
            for (int j = 0; j < v; ++j)
                for (int i = 0; i < v; ++i) {
                    double h = hill(o + i * CELL, o + j * CELL);
                    heights[(size_t)j * v + i] = (float)h;
                    lo = h < lo ? h : lo;
                    hi = h > hi ? h : hi;
                }
            auto* hf = new btHeightfieldTerrainShape(v, v, heights.data(), 1.0, lo, hi, 1, PHY_FLOAT, false);
            hf->setLocalScaling(btVector3(CELL, 1.0, CELL));
            shape = hf;
            // Bullet centres the terrain's AABB on the body's origin.
            t.setOrigin(btVector3(0, 0.5 * (lo + hi), 0));
        } else {
            shape = new btStaticPlaneShape(btVector3(0, 1, 0), 0);
        }
        auto* ground = new btRigidBody(0.0, new btDefaultMotionState(t), shape);
        world.addRigidBody(ground);

        raycaster = new btDefaultVehicleRaycaster(&world);
        btRaycastVehicle::btVehicleTuning tuning;
        tuning.m_suspensionStiffness = STIFFNESS / MASS;  // per unit chassis mass, as Rapier
        tuning.m_suspensionCompression = DAMPING / MASS;
        tuning.m_suspensionDamping = DAMPING / MASS;
        tuning.m_maxSuspensionTravelCm = REST * 100.0;
        tuning.m_maxSuspensionForce = 50000.0;
        btTransform offset;
        offset.setIdentity();
        offset.setOrigin(btVector3(0, 0.2, 0));
        chassis_shape.addChildShape(offset, &box_shape);
        // Solid-box inertia about the centre of mass, as VehicleSettings::inertia_vs.
        const double sx = 1.8, sy = 1.4, sz = 4.5;
        btVector3 inertia(MASS / 12 * (sy * sy + sz * sz), MASS / 12 * (sx * sx + sz * sz), MASS / 12 * (sx * sx + sy * sy));
        for (int i = 0; i < n; ++i) {
            double x, z;
            start(i, n, &x, &z);
            btTransform ct;
            ct.setIdentity();
            ct.setOrigin(btVector3(x, (heightfield ? hill(x, z) : 0.0) + 0.55, z));
            btRigidBody::btRigidBodyConstructionInfo info(MASS, new btDefaultMotionState(ct), &chassis_shape, inertia);
            auto* body = new btRigidBody(info);
            body->setActivationState(DISABLE_DEACTIVATION);
            world.addRigidBody(body);
            auto* car = new btRaycastVehicle(tuning, body, raycaster);
            car->setCoordinateSystem(0, 1, 2);
            const double pos[4][2] = {{0.8, 1.4}, {-0.8, 1.4}, {0.8, -1.4}, {-0.8, -1.4}};
            for (int w = 0; w < 4; ++w)
                car->addWheel(btVector3(pos[w][0], 0, pos[w][1]), btVector3(0, -1, 0), btVector3(-1, 0, 0),
                              REST, WHEEL_RADIUS, tuning, w < 2);
            world.addVehicle(car);
            cars.push_back(car);
        }
    }

    void step(int k) {
        double steer = k * DT >= STEER_TIME - 1e-9 ? STEER : 0.0;
        double engine = THROTTLE * ENGINE_FORCE * 0.5;
        for (auto* car : cars) {
            car->setSteeringValue(steer, 0);
            car->setSteeringValue(steer, 1);
            car->applyEngineForce(engine, 2);
            car->applyEngineForce(engine, 3);
        }
        world.stepSimulation(DT, 0);  // one fixed step of DT
    }
};

// The warm-up, kept out of callgrind's count.
__attribute__((noinline)) void warm_up(Scene& s) {
    for (int k = 0; k < WARMUP; ++k) s.step(k);
}

// The measured loop, not inlined so that callgrind can count exactly this.
__attribute__((noinline)) void measured_steps(Scene& s, int first, int steps) {
    for (int k = first; k < first + steps; ++k) s.step(k);
}

int main(int argc, char** argv) {
    if (argc != 4) {
        std::fprintf(stderr, "usage: %s flat|heightfield N STEPS\n", argv[0]);
        return 2;
    }
    bool hf = std::strcmp(argv[1], "flat") != 0;
    int n = std::atoi(argv[2]), steps = std::atoi(argv[3]);
    Scene s(hf, n);
    warm_up(s);
    auto t0 = std::chrono::steady_clock::now();
    measured_steps(s, WARMUP, steps);
    double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    bool ok = true;
    double far = 0;
    for (int i = 0; i < n; ++i) {
        const btTransform& t = s.cars[i]->getRigidBody()->getWorldTransform();
        double x, z;
        start(i, n, &x, &z);
        btVector3 p = t.getOrigin();
        far = std::fmax(far, std::sqrt((p.x() - x) * (p.x() - x) + (p.z() - z) * (p.z() - z)));
        btVector3 up = t.getBasis() * btVector3(0, 1, 0);
        ok = ok && up.y() > 0.5 && std::isfinite(p.y());
    }
    std::printf("%.6f %.3f %d\n", seconds, far, ok ? 1 : 0);
    return 0;
}
