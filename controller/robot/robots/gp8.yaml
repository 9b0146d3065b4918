# Yaskawa GP8: Yaskawa Motoman GP8 six-axis arm, 727 mm reach, 8 kg payload.
#
# Units in this file: millimetres and degrees (seconds for time); see sr4c.yaml for every key.
# Sources (facts carried over, the documents named):
# - geometry: ROS-Industrial motoman_gp8_support, gp8_macro.xacro (joint origins and axes;
#   flange and tool0): OPW a1 40, a2 -40, b 0, c1 330, c2 345, c3 340, c4 80 mm;
#   the DH rows below are derived from it (controller/robot/chain_dh.py) and the closed form
#   the controller detects from them is the OPW family (`controller robot show gp8`).
# - joint ranges, maximum joint speeds, rated payload: YASKAWA, "MOTOMAN GP8" data sheet (S, L,
#   U, R, B, T motion range and maximum speed, payload 8 kg, mass 32 kg).
#   Rated payload 8 kg (maximum 8 kg); arm weight 32 kg.
# - inertial data: estimated (no published URDF inertials): 75 % of the arm's weight shared
#   30/30/18/12/6/4 % over links 1-6, centres of mass midway along each DH link, cylinder
#   inertias; marked estimated.
# - marked assumed: accelerations (5x the speed per second) and jerks, encoders, gears, the
#   drives (peak joint torque 2.5x the worst gravity torque with the maximum payload, or more),
#   friction (7 % / 5 % of the rated joint torque) and the Cartesian limits.
# Note: Joints S, L, U, R, B, T are J1..J6; U is measured from the L arm as in the ROS-Industrial
#   URDF.
# The flange is DH frame 6: the ISO 9409-1 mounting flange (ROS-Industrial tool0), z out of it.
name: GP8
description: Yaskawa Motoman GP8 six-axis arm, 727 mm reach, 8 kg payload
rated_payload: 8      # kg, data sheet

# Standard DH (Formula 55): T_i = Rot(z, theta_i) Trans(0,0,d_i) Trans(a_i,0,0) Rot(x, alpha_i),
# theta_i = q_i + offset_i.
dh:
  - {a: 40, alpha: -90, d: 330, offset: 0}
  - {a: 345, alpha: 180, d: 0, offset: -90}
  - {a: 40, alpha: -90, d: 0, offset: 0}
  - {a: 0, alpha: 90, d: -340, offset: 0}
  - {a: 0, alpha: 90, d: 0, offset: 180}
  - {a: 0, alpha: 180, d: -80, offset: 180}

joints:
  - name: J1
    min: -170           # data sheet
    max: 170           # data sheet
    max_velocity: 455   # data sheet, deg/s
    max_acceleration: 2275   # assumed
    max_jerk: 22750   # assumed
    encoder_increments: 131072   # assumed: 17-bit absolute encoder
    gear_ratio: 66   # assumed
    drive: {rated_torque: 3.67, peak_torque: 11, rotor_inertia: 0.000147, load_inertia: 0.679,
            velocity_bandwidth: 100, position_bandwidth: 20}   # assumed; load_inertia: M(home)
    link: {mass: 7.2, com: [-20, 165, 0], inertia: [0.0721433, 0.0721433, 0.0116865, 0, 0, 0]}   # estimated
    friction: {viscous: 13.6, coulomb: 9.7}   # assumed
    gear_efficiency: 0.8   # assumed
  - name: J2
    min: -65           # data sheet
    max: 145           # data sheet
    max_velocity: 385   # data sheet, deg/s
    max_acceleration: 1925   # assumed
    max_jerk: 19250   # assumed
    encoder_increments: 131072   # assumed: 17-bit absolute encoder
    gear_ratio: 78   # assumed
    drive: {rated_torque: 4.02, peak_torque: 12.1, rotor_inertia: 0.000161, load_inertia: 1.92,
            velocity_bandwidth: 100, position_bandwidth: 20}   # assumed; load_inertia: M(home)
    link: {mass: 7.2, com: [-172.5, 0, 0], inertia: [0.076148, 0.076148, 0.00946607, 0, 0, 0]}   # estimated
    friction: {viscous: 17.6, coulomb: 12.5}   # assumed
    gear_efficiency: 0.8   # assumed
  - name: J3
    min: -70           # data sheet
    max: 190           # data sheet
    max_velocity: 520   # data sheet, deg/s
    max_acceleration: 2600   # assumed
    max_jerk: 26000   # assumed
    encoder_increments: 131072   # assumed: 17-bit absolute encoder
    gear_ratio: 58   # assumed
    drive: {rated_torque: 2.48, peak_torque: 7.43, rotor_inertia: 9.9e-05, load_inertia: 0.379,
            velocity_bandwidth: 100, position_bandwidth: 20}   # assumed; load_inertia: M(home)
    link: {mass: 4.32, com: [-20, 0, 0], inertia: [0.00523555, 0.00523555, 0.00448762, 0, 0, 0]}   # estimated
    friction: {viscous: 8.04, coulomb: 5.74}   # assumed
    gear_efficiency: 0.8   # assumed
  - name: J4
    min: -190           # data sheet
    max: 190           # data sheet
    max_velocity: 550   # data sheet, deg/s
    max_acceleration: 2750   # assumed
    max_jerk: 27500   # assumed
    encoder_increments: 131072   # assumed: 17-bit absolute encoder
    gear_ratio: 55   # assumed
    drive: {rated_torque: 0.834, peak_torque: 2.5, rotor_inertia: 3.34e-05, load_inertia: 0.0321,
            velocity_bandwidth: 120, position_bandwidth: 25}   # assumed; load_inertia: M(home)
    link: {mass: 2.88, com: [0, 170, 0], inertia: [0.0288893, 0.0288893, 0.00229055, 0, 0, 0]}   # estimated
    friction: {viscous: 2.57, coulomb: 1.83}   # assumed
    gear_efficiency: 0.8   # assumed
  - name: J5
    min: -135           # data sheet
    max: 135           # data sheet
    max_velocity: 550   # data sheet, deg/s
    max_acceleration: 2750   # assumed
    max_jerk: 27500   # assumed
    encoder_increments: 131072   # assumed: 17-bit absolute encoder
    gear_ratio: 55   # assumed
    drive: {rated_torque: 0.821, peak_torque: 2.46, rotor_inertia: 3.28e-05, load_inertia: 0.00322,
            velocity_bandwidth: 120, position_bandwidth: 25}   # assumed; load_inertia: M(home)
    link: {mass: 1.44, com: [0, 0, 0], inertia: [0.000981666, 0.000981666, 0.000841428, 0, 0, 0]}   # estimated
    friction: {viscous: 2.53, coulomb: 1.81}   # assumed
    gear_efficiency: 0.8   # assumed
  - name: J6
    min: -360           # data sheet
    max: 360           # data sheet
    max_velocity: 1000   # data sheet, deg/s
    max_acceleration: 5000   # assumed
    max_jerk: 50000   # assumed
    encoder_increments: 131072   # assumed: 17-bit absolute encoder
    gear_ratio: 30   # assumed
    drive: {rated_torque: 1.82, peak_torque: 5.46, rotor_inertia: 7.28e-05, load_inertia: 0.00039,
            velocity_bandwidth: 120, position_bandwidth: 25}   # assumed; load_inertia: M(home)
    link: {mass: 0.96, com: [0, 0, -40], inertia: [0.000706775, 0.000706775, 0.00038955, 0, 0, 0]}   # estimated
    friction: {viscous: 3.06, coulomb: 2.18}   # assumed
    gear_efficiency: 0.8   # assumed

# Tool centre point relative to the flange, and the base relative to the world: x y z rx ry rz
# (mm, deg, RPY Z-Y-X). Default tool: none (the flange); set one per program or with TOOL.
tool: [0, 0, 0, 0, 0, 0]
base: [0, 0, 0, 0, 0, 0]

# Home position (joint degrees): the wrist not singular, inside every limit.
home: [0, 0, 0, 0, -90, 0]

# Cartesian motion limits for the planner (assumed).
max_tcp_speed: 2000   # assumed
max_tcp_acceleration: 10000   # assumed
max_tcp_jerk: 100000   # assumed
max_orientation_speed: 360   # assumed
