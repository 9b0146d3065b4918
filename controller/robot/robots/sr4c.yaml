# SR4C six-axis arm of the seed paper ("S-Velocity Profile of Industrial Robot Based on NURBS
# Curve and Slerp Interpolation"), Table 1, with the joint zero offsets under which Table 2
# reproduces (see docs/robot.md).
#
# Units in this file: millimetres and degrees (seconds for time).
# Values marked "assumed" are not in the paper: they are plausible for a 4 kg-payload six-axis
# arm of this size (compare ABB IRB 120, Yaskawa GP4) and are ours to change.
name: SR4C
description: Six-axis 4 kg-payload arm with a spherical wrist (seed paper, Table 1)

# Standard DH (Formula 55): T_i = Rot(z, theta_i) Trans(0,0,d_i) Trans(a_i,0,0) Rot(x, alpha_i),
# theta_i = q_i + offset_i.
dh:
  - {a: 40,  alpha: 90,  d: 330, offset: 0}
  - {a: 315, alpha: 0,   d: 0,   offset: 90}
  - {a: 70,  alpha: 90,  d: 0,   offset: 0}
  - {a: 0,   alpha: -90, d: 310, offset: 0}
  - {a: 0,   alpha: 90,  d: 0,   offset: -90}
  - {a: 0,   alpha: 0,   d: 70,  offset: 90}

# Per joint. Position limits from Table 1; the rest assumed.
#   max_velocity deg/s, max_acceleration deg/s^2, max_jerk deg/s^3,
#   encoder_increments per motor revolution, gear_ratio motor turns per joint turn,
#   drive: servo parameters for the emulated drive's axis model (assumed):
#     rated_torque / peak_torque  N m at the motor shaft,
#     rotor_inertia kg m^2 at the motor, load_inertia kg m^2 at the joint (nominal, arm stretched),
#     velocity_bandwidth / position_bandwidth  Hz of the drive's control loops;
#   link (assumed): the rigid body that joint moves: mass kg, centre of mass com mm and
#     inertia kg m^2 about the centre of mass ([ixx, iyy, izz, ixy, ixz, iyz]), both in the link's
#     DH frame {i} (the frame at the link's far end, as in Corke's Robotics Toolbox). Estimated
#     as aluminium cylinders of the link's length with the motors lumped in, scaled so the arm's
#     moving mass (15.3 kg; 21 kg with the base) matches 4 kg-payload arms of this reach (ABB IRB
#     120: 25 kg, Yaskawa GP4: 27 kg, both with their base);
#   friction (assumed): viscous N m s/rad and Coulomb N m at the joint (3-5 % of the rated joint
#     torque, typical of strain-wave gears);
#   gear_efficiency (assumed): share of the power the gear passes on (0 < eta <= 1); the loss is
#     modelled as a load-dependent friction;
#   switches (optional, deg, assumed): the emulated drive's home switch (a cam active at and
#     above `home`; `home_active: below` for one active below it) and limit switches (active at
#     and beyond their positions), read on 0x60FD and used by homing (0x6098 methods 1-6, 17-22).
joints:
  - name: J1
    min: -180
    max: 180
    max_velocity: 200         # assumed
    max_acceleration: 800     # assumed
    max_jerk: 8000            # assumed
    encoder_increments: 131072  # assumed: 17-bit absolute encoder
    gear_ratio: 121           # assumed: strain-wave gear
    drive: {rated_torque: 0.64, peak_torque: 1.91, rotor_inertia: 2.6e-5, load_inertia: 0.60,
            velocity_bandwidth: 100, position_bandwidth: 20}
    link: {mass: 5.0, com: [-20, -100, 0], inertia: [0.0322, 0.0123, 0.0322, 0, 0, 0]}   # assumed
    friction: {viscous: 6.0, coulomb: 4.0}   # assumed
    gear_efficiency: 0.8      # assumed: strain-wave gear at rated load
    switches: {home: 0, negative_limit: -178, positive_limit: 178}   # assumed
  - name: J2
    min: -130
    max: 80
    max_velocity: 200         # assumed
    max_acceleration: 800     # assumed
    max_jerk: 8000            # assumed
    encoder_increments: 131072  # assumed
    gear_ratio: 121           # assumed
    drive: {rated_torque: 1.27, peak_torque: 3.82, rotor_inertia: 5.0e-5, load_inertia: 0.80,
            velocity_bandwidth: 100, position_bandwidth: 20}
    link: {mass: 4.5, com: [-160, 0, 20], inertia: [0.0056, 0.0400, 0.0400, 0, 0, 0]}   # assumed
    friction: {viscous: 8.0, coulomb: 6.0}   # assumed
    gear_efficiency: 0.8      # assumed: strain-wave gear at rated load
    switches: {home: 0, negative_limit: -128, positive_limit: 78}   # assumed
  - name: J3
    min: -70
    max: 160
    max_velocity: 250         # assumed
    max_acceleration: 1000    # assumed
    max_jerk: 10000           # assumed
    encoder_increments: 131072  # assumed
    gear_ratio: 101           # assumed
    drive: {rated_torque: 0.64, peak_torque: 1.91, rotor_inertia: 2.6e-5, load_inertia: 0.25,
            velocity_bandwidth: 100, position_bandwidth: 20}
    link: {mass: 2.5, com: [-20, 0, 40], inertia: [0.0063, 0.0063, 0.0031, 0, 0, 0]}   # assumed
    friction: {viscous: 4.0, coulomb: 3.0}   # assumed
    gear_efficiency: 0.8      # assumed: strain-wave gear at rated load
    switches: {home: 0, negative_limit: -68, positive_limit: 158}   # assumed
  - name: J4
    min: -240
    max: 240
    max_velocity: 320         # assumed
    max_acceleration: 1600    # assumed
    max_jerk: 16000           # assumed
    encoder_increments: 131072  # assumed
    gear_ratio: 80            # assumed
    drive: {rated_torque: 0.32, peak_torque: 0.95, rotor_inertia: 1.0e-5, load_inertia: 0.02,
            velocity_bandwidth: 120, position_bandwidth: 25}
    link: {mass: 2.0, com: [0, 120, 0], inertia: [0.0112, 0.0016, 0.0112, 0, 0, 0]}   # assumed
    friction: {viscous: 1.0, coulomb: 1.0}   # assumed
    gear_efficiency: 0.8      # assumed: strain-wave gear at rated load
    switches: {home: 0, negative_limit: -238, positive_limit: 238}   # assumed
  - name: J5
    min: -30
    max: 200
    max_velocity: 320         # assumed
    max_acceleration: 1600    # assumed
    max_jerk: 16000           # assumed
    encoder_increments: 131072  # assumed
    gear_ratio: 80            # assumed
    drive: {rated_torque: 0.32, peak_torque: 0.95, rotor_inertia: 1.0e-5, load_inertia: 0.02,
            velocity_bandwidth: 120, position_bandwidth: 25}
    link: {mass: 1.0, com: [0, 0, 10], inertia: [0.00098, 0.00098, 0.00061, 0, 0, 0]}   # assumed
    friction: {viscous: 1.0, coulomb: 1.0}   # assumed
    gear_efficiency: 0.8      # assumed: strain-wave gear at rated load
    switches: {home: 30, negative_limit: -28, positive_limit: 198}   # assumed
  - name: J6
    min: -360
    max: 360
    max_velocity: 420         # assumed
    max_acceleration: 2400    # assumed
    max_jerk: 24000           # assumed
    encoder_increments: 131072  # assumed
    gear_ratio: 50            # assumed
    drive: {rated_torque: 0.16, peak_torque: 0.48, rotor_inertia: 0.5e-5, load_inertia: 0.01,
            velocity_bandwidth: 150, position_bandwidth: 30}
    link: {mass: 0.3, com: [0, 0, -10], inertia: [0.000078, 0.000078, 0.000135, 0, 0, 0]}   # assumed
    friction: {viscous: 0.4, coulomb: 0.4}   # assumed
    gear_efficiency: 0.8      # assumed: strain-wave gear at rated load
    switches: {home: 0, negative_limit: -358, positive_limit: 358}   # assumed

# Tool centre point relative to the flange, and the base relative to the world: x y z rx ry rz
# (mm, deg, RPY Z-Y-X). The paper's Table 2 poses are of the flange, so the default tool is none.
tool: [0, 0, 0, 0, 0, 0]
base: [0, 0, 0, 0, 0, 0]

# Home position (joint degrees): the wrist not singular, inside every limit.
home: [0, 0, 0, 0, 30, 0]

# Cartesian motion limits for the planner (assumed).
max_tcp_speed: 2000          # assumed: mm/s, the top programmable TCP speed
max_tcp_acceleration: 10000  # assumed: mm/s^2
max_tcp_jerk: 100000         # assumed: mm/s^3
max_orientation_speed: 360   # assumed: deg/s
