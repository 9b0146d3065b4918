# Staubli TX2-60: Staubli TX2-60 six-axis arm, 670 mm reach, 3.5 kg nominal payload (4.5 kg maximum), 20 mm shoulder offset.
#
# Units in this file: millimetres and degrees (seconds for time); see sr4c.yaml for every key.
# Sources (facts carried over, the documents named):
# - geometry: ROS-Industrial staubli_experimental tx2_60_support, tx2_60_macro.xacro (joint
#   origins and axes): OPW a1 0, a2 0, b 20 (the shoulder offset), c1 375, c2 290, c3 310, c4 70
#   mm;
#   the DH rows below are derived from it (controller/robot/chain_dh.py) and the closed form
#   the controller detects from them is the OPW family (`controller robot show tx2_60`).
# - joint ranges, maximum joint speeds, rated payload: Staubli, "TX2-60 Industrial robot" data
#   sheet (nominal payload 3.5 kg, maximum 4.5 kg, amplitudes and nominal speeds); speeds and
#   ranges as in the ROS-Industrial URDF (nominal velocities).
#   Rated payload 3.5 kg (maximum 4.5 kg); arm weight 51.4 kg.
# - inertial data: link masses from the ROS-Industrial staubli_experimental tx2_60_support URDF; centres of mass and inertias estimated (the URDF's centres of mass are not given in its joint frames), marked.
# - marked assumed: accelerations (5x the speed per second) and jerks, encoders, gears, the
#   drives (peak joint torque 2.5x the worst gravity torque with the maximum payload, or more),
#   friction (7 % / 5 % of the rated joint torque) and the Cartesian limits.
# The flange is DH frame 6: the ISO 9409-1 mounting flange (ROS-Industrial tool0), z out of it.
name: TX2-60
description: Staubli TX2-60 six-axis arm, 670 mm reach, 3.5 kg nominal payload (4.5 kg maximum), 20 mm shoulder offset
rated_payload: 3.5      # kg, data sheet

# Standard DH (Formula 55): T_i = Rot(z, theta_i) Trans(0,0,d_i) Trans(a_i,0,0) Rot(x, alpha_i),
# theta_i = q_i + offset_i.
dh:
  - {a: 0, alpha: 90, d: 375, offset: 180}
  - {a: 290, alpha: 0, d: 0, offset: 90}
  - {a: 0, alpha: 90, d: 20, offset: 90}
  - {a: 0, alpha: 90, d: 310, offset: 180}
  - {a: 0, alpha: 90, d: 0, offset: 180}
  - {a: 0, alpha: 0, d: 70, offset: 0}

joints:
  - name: J1
    min: -180           # data sheet
    max: 180           # data sheet
    max_velocity: 435   # data sheet, deg/s
    max_acceleration: 2175   # assumed
    max_jerk: 21750   # assumed
    encoder_increments: 131072   # assumed: 17-bit absolute encoder
    gear_ratio: 69   # assumed
    drive: {rated_torque: 1.96, peak_torque: 5.88, rotor_inertia: 7.84e-05, load_inertia: 0.542,
            velocity_bandwidth: 100, position_bandwidth: 20}   # assumed; load_inertia: M(home)
    link: {mass: 16.9346, com: [0, -187.5, 0], inertia: [0.217474, 0.217474, 0.0380435, 0, 0, 0]}   # mass: ROS-I URDF; com, inertia estimated
    friction: {viscous: 7.57, coulomb: 5.41}   # assumed
    gear_efficiency: 0.8   # assumed
  - name: J2
    min: -127.5           # data sheet
    max: 127.5           # data sheet
    max_velocity: 385   # data sheet, deg/s
    max_acceleration: 1925   # assumed
    max_jerk: 19250   # assumed
    encoder_increments: 131072   # assumed: 17-bit absolute encoder
    gear_ratio: 78   # assumed
    drive: {rated_torque: 2.72, peak_torque: 8.15, rotor_inertia: 0.000109, load_inertia: 1.54,
            velocity_bandwidth: 100, position_bandwidth: 20}   # assumed; load_inertia: M(home)
    link: {mass: 12.9871, com: [-145, 0, 0], inertia: [0.102834, 0.102834, 0.0236322, 0, 0, 0]}   # mass: ROS-I URDF; com, inertia estimated
    friction: {viscous: 11.9, coulomb: 8.48}   # assumed
    gear_efficiency: 0.8   # assumed
  - name: J3
    min: -152.5           # data sheet
    max: 152.5           # data sheet
    max_velocity: 500   # data sheet, deg/s
    max_acceleration: 2500   # assumed
    max_jerk: 25000   # assumed
    encoder_increments: 131072   # assumed: 17-bit absolute encoder
    gear_ratio: 60   # assumed
    drive: {rated_torque: 1.41, peak_torque: 4.23, rotor_inertia: 5.64e-05, load_inertia: 0.185,
            velocity_bandwidth: 100, position_bandwidth: 20}   # assumed; load_inertia: M(home)
    link: {mass: 7.50151, com: [0, -10, 0], inertia: [0.0125829, 0.0125829, 0.0107854, 0, 0, 0]}   # mass: ROS-I URDF; com, inertia estimated
    friction: {viscous: 4.74, coulomb: 3.38}   # assumed
    gear_efficiency: 0.8   # assumed
  - name: J4
    min: -270           # data sheet
    max: 270           # data sheet
    max_velocity: 995   # data sheet, deg/s
    max_acceleration: 4975   # assumed
    max_jerk: 49750   # assumed
    encoder_increments: 131072   # assumed: 17-bit absolute encoder
    gear_ratio: 30   # assumed
    drive: {rated_torque: 2.18, peak_torque: 6.54, rotor_inertia: 8.71e-05, load_inertia: 0.0395,
            velocity_bandwidth: 120, position_bandwidth: 25}   # assumed; load_inertia: M(home)
    link: {mass: 4.54015, com: [0, -155, 0], inertia: [0.0388579, 0.0388579, 0.00499773, 0, 0, 0]}   # mass: ROS-I URDF; com, inertia estimated
    friction: {viscous: 3.66, coulomb: 2.61}   # assumed
    gear_efficiency: 0.8   # assumed
  - name: J5
    min: -121           # data sheet
    max: 132.5           # data sheet
    max_velocity: 1065   # data sheet, deg/s
    max_acceleration: 5325   # assumed
    max_jerk: 53250   # assumed
    encoder_increments: 131072   # assumed: 17-bit absolute encoder
    gear_ratio: 30   # assumed
    drive: {rated_torque: 2.25, peak_torque: 6.74, rotor_inertia: 8.99e-05, load_inertia: 0.000596,
            velocity_bandwidth: 120, position_bandwidth: 25}   # assumed; load_inertia: M(home)
    link: {mass: 0.56876, com: [0, 0, 0], inertia: [0.000536642, 0.000536642, 0.000459979, 0, 0, 0]}   # mass: ROS-I URDF; com, inertia estimated
    friction: {viscous: 3.77, coulomb: 2.7}   # assumed
    gear_efficiency: 0.8   # assumed
  - name: J6
    min: -270           # data sheet
    max: 270           # data sheet
    max_velocity: 1445   # data sheet, deg/s
    max_acceleration: 7225   # assumed
    max_jerk: 72250   # assumed
    encoder_increments: 131072   # assumed: 17-bit absolute encoder
    gear_ratio: 30   # assumed
    drive: {rated_torque: 2.63, peak_torque: 7.88, rotor_inertia: 0.000105, load_inertia: 1.74e-05,
            velocity_bandwidth: 120, position_bandwidth: 25}   # assumed; load_inertia: M(home)
    link: {mass: 0.03098, com: [0, 0, -35], inertia: [2.13497e-05, 2.13497e-05, 1.73991e-05, 0, 0, 0]}   # mass: ROS-I URDF; com, inertia estimated
    friction: {viscous: 4.41, coulomb: 3.15}   # assumed
    gear_efficiency: 0.8   # assumed

# Tool centre point relative to the flange, and the base relative to the world: x y z rx ry rz
# (mm, deg, RPY Z-Y-X). Default tool: none (the flange); set one per program or with TOOL.
tool: [0, 0, 0, 0, 0, 0]
base: [0, 0, 0, 0, 0, 0]

# Home position (joint degrees): the wrist not singular, inside every limit.
home: [0, 0, 90, 0, 90, 0]

# Cartesian motion limits for the planner (assumed).
max_tcp_speed: 2000   # assumed
max_tcp_acceleration: 10000   # assumed
max_tcp_jerk: 100000   # assumed
max_orientation_speed: 360   # assumed
