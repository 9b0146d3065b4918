# KUKA KR 6 R700 sixx: KUKA KR AGILUS six-axis arm, 706.7 mm reach, 3 kg rated payload (6 kg maximum).
#
# Units in this file: millimetres and degrees (seconds for time); see sr4c.yaml for every key.
# Sources (facts carried over, the documents named):
# - geometry: opw_kinematics (ROS-Industrial) parameters of the KR 6 R700 sixx: a1 25, a2 -35, b
#   0, c1 400, c2 315, c3 365, c4 80 mm, offsets (0, -90, 0, 0, 0, 0) deg, axis signs (-, +, +,
#   -, +, -) in ROS-Industrial (= KUKA controller) joint values;
#   the DH rows below are derived from it (controller/robot/chain_dh.py) and the closed form
#   the controller detects from them is the OPW family (`controller robot show kr6_r700`).
# - joint ranges, maximum joint speeds, rated payload: KUKA Roboter GmbH, "KR AGILUS sixx -
#   Specification" (KR 6 R700 sixx: axis data, payload, weight 50 kg).
#   Rated payload 3 kg (maximum 6 kg); arm weight 50 kg.
# - inertial data: estimated (no published URDF inertials): 75 % of the arm's weight shared
#   30/30/18/12/6/4 % over links 1-6, centres of mass midway along each DH link, cylinder
#   inertias; marked estimated.
# - marked assumed: accelerations (5x the speed per second) and jerks, encoders, gears, the
#   drives (peak joint torque 2.5x the worst gravity torque with the maximum payload, or more),
#   friction (7 % / 5 % of the rated joint torque) and the Cartesian limits.
# Note: A1 turns counter-clockwise seen from above here (DH +z); KUKA counts A1 clockwise, so J1
#   here is -A1 of the KUKA pendant (its range is symmetric). A4 and A6 likewise follow their
#   DH axes.
# The flange is DH frame 6: the ISO 9409-1 mounting flange (ROS-Industrial tool0), z out of it.
name: KR 6 R700 sixx
description: KUKA KR AGILUS six-axis arm, 706.7 mm reach, 3 kg rated payload (6 kg maximum)
rated_payload: 3      # kg, data sheet

# Standard DH (Formula 55): T_i = Rot(z, theta_i) Trans(0,0,d_i) Trans(a_i,0,0) Rot(x, alpha_i),
# theta_i = q_i + offset_i.
dh:
  - {a: 25, alpha: -90, d: 400, offset: 0}
  - {a: 315, alpha: 0, d: 0, offset: 0}
  - {a: 35, alpha: 90, d: 0, offset: -90}
  - {a: 0, alpha: 90, d: -365, offset: 180}
  - {a: 0, alpha: 90, d: 0, offset: 180}
  - {a: 0, alpha: 180, d: -80, offset: 180}

joints:
  - name: J1
    min: -170           # data sheet
    max: 170           # data sheet
    max_velocity: 360   # data sheet, deg/s
    max_acceleration: 1800   # assumed
    max_jerk: 18000   # assumed
    encoder_increments: 131072   # assumed: 17-bit absolute encoder
    gear_ratio: 83   # assumed
    drive: {rated_torque: 2.07, peak_torque: 6.22, rotor_inertia: 8.29e-05, load_inertia: 1.12,
            velocity_bandwidth: 100, position_bandwidth: 20}   # assumed; load_inertia: M(home)
    link: {mass: 11.25, com: [-12.5, 200, 0], inertia: [0.166865, 0.166865, 0.0325589, 0, 0, 0]}   # estimated
    friction: {viscous: 9.64, coulomb: 6.88}   # assumed
    gear_efficiency: 0.8   # assumed
  - name: J2
    min: -190           # data sheet
    max: 45           # data sheet
    max_velocity: 300   # data sheet, deg/s
    max_acceleration: 1500   # assumed
    max_jerk: 15000   # assumed
    encoder_increments: 131072   # assumed: 17-bit absolute encoder
    gear_ratio: 100   # assumed
    drive: {rated_torque: 2.84, peak_torque: 8.53, rotor_inertia: 0.000114, load_inertia: 2.7,
            velocity_bandwidth: 100, position_bandwidth: 20}   # assumed; load_inertia: M(home)
    link: {mass: 11.25, com: [-157.5, 0, 0], inertia: [0.10621, 0.10621, 0.0263727, 0, 0, 0]}   # estimated
    friction: {viscous: 15.9, coulomb: 11.4}   # assumed
    gear_efficiency: 0.8   # assumed
  - name: J3
    min: -120           # data sheet
    max: 156           # data sheet
    max_velocity: 360   # data sheet, deg/s
    max_acceleration: 1800   # assumed
    max_jerk: 18000   # assumed
    encoder_increments: 131072   # assumed: 17-bit absolute encoder
    gear_ratio: 83   # assumed
    drive: {rated_torque: 1.42, peak_torque: 4.25, rotor_inertia: 5.67e-05, load_inertia: 0.685,
            velocity_bandwidth: 100, position_bandwidth: 20}   # assumed; load_inertia: M(home)
    link: {mass: 6.75, com: [-17.5, 0, 0], inertia: [0.0145864, 0.0145864, 0.0125026, 0, 0, 0]}   # estimated
    friction: {viscous: 6.59, coulomb: 4.7}   # assumed
    gear_efficiency: 0.8   # assumed
  - name: J4
    min: -185           # data sheet
    max: 185           # data sheet
    max_velocity: 381   # data sheet, deg/s
    max_acceleration: 1905   # assumed
    max_jerk: 19050   # assumed
    encoder_increments: 131072   # assumed: 17-bit absolute encoder
    gear_ratio: 79   # assumed
    drive: {rated_torque: 0.412, peak_torque: 1.24, rotor_inertia: 1.65e-05, load_inertia: 0.0596,
            velocity_bandwidth: 120, position_bandwidth: 25}   # assumed; load_inertia: M(home)
    link: {mass: 4.5, com: [0, 182.5, 0], inertia: [0.0531501, 0.0531501, 0.00638155, 0, 0, 0]}   # estimated
    friction: {viscous: 1.82, coulomb: 1.3}   # assumed
    gear_efficiency: 0.8   # assumed
  - name: J5
    min: -120           # data sheet
    max: 120           # data sheet
    max_velocity: 388   # data sheet, deg/s
    max_acceleration: 1940   # assumed
    max_jerk: 19400   # assumed
    encoder_increments: 131072   # assumed: 17-bit absolute encoder
    gear_ratio: 77   # assumed
    drive: {rated_torque: 0.416, peak_torque: 1.25, rotor_inertia: 1.66e-05, load_inertia: 0.00648,
            velocity_bandwidth: 120, position_bandwidth: 25}   # assumed; load_inertia: M(home)
    link: {mass: 2.25, com: [0, 0, 0], inertia: [0.00273495, 0.00273495, 0.00234424, 0, 0, 0]}   # estimated
    friction: {viscous: 1.79, coulomb: 1.28}   # assumed
    gear_efficiency: 0.8   # assumed
  - name: J6
    min: -350           # data sheet
    max: 350           # data sheet
    max_velocity: 615   # data sheet, deg/s
    max_acceleration: 3075   # assumed
    max_jerk: 30750   # assumed
    encoder_increments: 131072   # assumed: 17-bit absolute encoder
    gear_ratio: 49   # assumed
    drive: {rated_torque: 0.685, peak_torque: 2.06, rotor_inertia: 2.74e-05, load_inertia: 0.00109,
            velocity_bandwidth: 120, position_bandwidth: 25}   # assumed; load_inertia: M(home)
    link: {mass: 1.5, com: [0, 0, -40], inertia: [0.00134265, 0.00134265, 0.0010853, 0, 0, 0]}   # estimated
    friction: {viscous: 1.88, coulomb: 1.34}   # assumed
    gear_efficiency: 0.8   # assumed

# Tool centre point relative to the flange, and the base relative to the world: x y z rx ry rz
# (mm, deg, RPY Z-Y-X). Default tool: none (the flange); set one per program or with TOOL.
tool: [0, 0, 0, 0, 0, 0]
base: [0, 0, 0, 0, 0, 0]

# Home position (joint degrees): the wrist not singular, inside every limit.
home: [0, -90, 90, 0, 90, 0]

# Cartesian motion limits for the planner (assumed).
max_tcp_speed: 2000   # assumed
max_tcp_acceleration: 10000   # assumed
max_tcp_jerk: 100000   # assumed
max_orientation_speed: 360   # assumed
