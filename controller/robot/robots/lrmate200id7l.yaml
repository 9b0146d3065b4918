# FANUC LR Mate 200iD/7L: FANUC LR Mate 200iD/7L six-axis arm, 911 mm reach, 7 kg payload.
#
# Units in this file: millimetres and degrees (seconds for time); see sr4c.yaml for every key.
# Sources (facts carried over, the documents named):
# - geometry: ROS-Industrial fanuc_lrmate200id_support, lrmate200id7l_macro.xacro (joint origins
#   and axes; tool0): OPW a1 50, a2 -35, b 0, c1 330, c2 440, c3 420, c4 80 mm;
#   the DH rows below are derived from it (controller/robot/chain_dh.py) and the closed form
#   the controller detects from them is the OPW family (`controller robot show lrmate200id7l`).
# - joint ranges, maximum joint speeds, rated payload: FANUC, "LR Mate 200iD series" data sheet
#   (LR Mate 200iD/7L: motion range, maximum speed, payload 7 kg, mass 27 kg); ranges as in the
#   ROS-Industrial URDF.
#   Rated payload 7 kg (maximum 7 kg); arm weight 27 kg.
# - inertial data: estimated (no published URDF inertials): 75 % of the arm's weight shared
#   30/30/18/12/6/4 % over links 1-6, centres of mass midway along each DH link, cylinder
#   inertias; marked estimated.
# - marked assumed: accelerations (5x the speed per second) and jerks, encoders, gears, the
#   drives (peak joint torque 2.5x the worst gravity torque with the maximum payload, or more),
#   friction (7 % / 5 % of the rated joint torque) and the Cartesian limits.
# Note: Joint values are ROS-Industrial's: J3 is measured from the upper arm, so the FANUC
#   pendant's J3 is J3 - J2 here (the J2/J3 interaction), and the J3 range is the ROS-
#   Industrial one.
# The flange is DH frame 6: the ISO 9409-1 mounting flange (ROS-Industrial tool0), z out of it.
name: LR Mate 200iD/7L
description: FANUC LR Mate 200iD/7L six-axis arm, 911 mm reach, 7 kg payload
rated_payload: 7      # kg, data sheet

# Standard DH (Formula 55): T_i = Rot(z, theta_i) Trans(0,0,d_i) Trans(a_i,0,0) Rot(x, alpha_i),
# theta_i = q_i + offset_i.
dh:
  - {a: 50, alpha: -90, d: 330, offset: 0}
  - {a: 440, alpha: 180, d: 0, offset: -90}
  - {a: 35, alpha: -90, d: 0, offset: 0}
  - {a: 0, alpha: 90, d: -420, offset: 0}
  - {a: 0, alpha: 90, d: 0, offset: 180}
  - {a: 0, alpha: 180, d: -80, offset: 180}

joints:
  - name: J1
    min: -170           # data sheet
    max: 170           # data sheet
    max_velocity: 370   # data sheet, deg/s
    max_acceleration: 1850   # assumed
    max_jerk: 18500   # assumed
    encoder_increments: 131072   # assumed: 17-bit absolute encoder
    gear_ratio: 81   # assumed
    drive: {rated_torque: 2.98, peak_torque: 8.94, rotor_inertia: 0.000119, load_inertia: 0.852,
            velocity_bandwidth: 100, position_bandwidth: 20}   # assumed; load_inertia: M(home)
    link: {mass: 6.075, com: [-25, 165, 0], inertia: [0.0636198, 0.0636198, 0.0144471, 0, 0, 0]}   # estimated
    friction: {viscous: 13.5, coulomb: 9.66}   # assumed
    gear_efficiency: 0.8   # assumed
  - name: J2
    min: -100           # data sheet
    max: 145           # data sheet
    max_velocity: 310   # data sheet, deg/s
    max_acceleration: 1550   # assumed
    max_jerk: 15500   # assumed
    encoder_increments: 131072   # assumed: 17-bit absolute encoder
    gear_ratio: 97   # assumed
    drive: {rated_torque: 3.4, peak_torque: 10.2, rotor_inertia: 0.000136, load_inertia: 2.52,
            velocity_bandwidth: 100, position_bandwidth: 20}   # assumed; load_inertia: M(home)
    link: {mass: 6.075, com: [-220, 0, 0], inertia: [0.103861, 0.103861, 0.0117022, 0, 0, 0]}   # estimated
    friction: {viscous: 18.5, coulomb: 13.2}   # assumed
    gear_efficiency: 0.8   # assumed
  - name: J3
    min: -70           # data sheet
    max: 213           # data sheet
    max_velocity: 410   # data sheet, deg/s
    max_acceleration: 2050   # assumed
    max_jerk: 20500   # assumed
    encoder_increments: 131072   # assumed: 17-bit absolute encoder
    gear_ratio: 73   # assumed
    drive: {rated_torque: 1.86, peak_torque: 5.58, rotor_inertia: 7.44e-05, load_inertia: 0.481,
            velocity_bandwidth: 100, position_bandwidth: 20}   # assumed; load_inertia: M(home)
    link: {mass: 3.645, com: [-17.5, 0, 0], inertia: [0.00647231, 0.00647231, 0.00554769, 0, 0, 0]}   # estimated
    friction: {viscous: 7.61, coulomb: 5.43}   # assumed
    gear_efficiency: 0.8   # assumed
  - name: J4
    min: -190           # data sheet
    max: 190           # data sheet
    max_velocity: 550   # data sheet, deg/s
    max_acceleration: 2750   # assumed
    max_jerk: 27500   # assumed
    encoder_increments: 131072   # assumed: 17-bit absolute encoder
    gear_ratio: 55   # assumed
    drive: {rated_torque: 0.805, peak_torque: 2.42, rotor_inertia: 3.22e-05, load_inertia: 0.0403,
            velocity_bandwidth: 120, position_bandwidth: 25}   # assumed; load_inertia: M(home)
    link: {mass: 2.43, com: [0, 210, 0], inertia: [0.0371368, 0.0371368, 0.00283163, 0, 0, 0]}   # estimated
    friction: {viscous: 2.48, coulomb: 1.77}   # assumed
    gear_efficiency: 0.8   # assumed
  - name: J5
    min: -125           # data sheet
    max: 125           # data sheet
    max_velocity: 545   # data sheet, deg/s
    max_acceleration: 2725   # assumed
    max_jerk: 27250   # assumed
    encoder_increments: 131072   # assumed: 17-bit absolute encoder
    gear_ratio: 55   # assumed
    drive: {rated_torque: 0.781, peak_torque: 2.34, rotor_inertia: 3.12e-05, load_inertia: 0.00318,
            velocity_bandwidth: 120, position_bandwidth: 25}   # assumed; load_inertia: M(home)
    link: {mass: 1.215, com: [0, 0, 0], inertia: [0.00121356, 0.00121356, 0.00104019, 0, 0, 0]}   # estimated
    friction: {viscous: 2.41, coulomb: 1.72}   # assumed
    gear_efficiency: 0.8   # assumed
  - name: J6
    min: -360           # data sheet
    max: 360           # data sheet
    max_velocity: 1000   # data sheet, deg/s
    max_acceleration: 5000   # assumed
    max_jerk: 50000   # assumed
    encoder_increments: 131072   # assumed: 17-bit absolute encoder
    gear_ratio: 30   # assumed
    drive: {rated_torque: 1.82, peak_torque: 5.46, rotor_inertia: 7.28e-05, load_inertia: 0.000482,
            velocity_bandwidth: 120, position_bandwidth: 25}   # assumed; load_inertia: M(home)
    link: {mass: 0.81, com: [0, 0, -40], inertia: [0.000672785, 0.000672785, 0.00048157, 0, 0, 0]}   # estimated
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
