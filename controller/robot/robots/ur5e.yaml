# Universal Robots UR5e: Universal Robots UR5e collaborative six-axis arm, 850 mm reach, 5 kg payload.
#
# Units in this file: millimetres and degrees (seconds for time); see sr4c.yaml for every key.
# Sources (facts carried over, the documents named):
# - geometry: Universal Robots, "DH parameters for calculations of kinematics and dynamics"
#   (UR5e: d1 162.5, a2 -425, a3 -392.2, d4 133.3, d5 99.7, d6 99.6 mm, alpha 90, 0, 0, 90, -90,
#   0 deg);
#   the DH rows below are derived from it (controller/robot/chain_dh.py) and the closed form
#   the controller detects from them is the UR family (`controller robot show ur5e`).
# - joint ranges, maximum joint speeds, rated payload: Universal Robots, "UR5e Technical
#   specifications" (working range +-360 deg and maximum speed 180 deg/s on every joint, payload
#   5 kg, weight 20.6 kg).
#   Rated payload 5 kg (maximum 5 kg); arm weight 20.6 kg.
# - inertial data: masses and centres of mass in the DH frames from Universal Robots, "DH parameters for calculations of kinematics and dynamics" (UR5e); inertias estimated (cylinders), marked.
# - marked assumed: accelerations (5x the speed per second) and jerks, encoders, gears, the
#   drives (peak joint torque 2.5x the worst gravity torque with the maximum payload, or more),
#   friction (7 % / 5 % of the rated joint torque) and the Cartesian limits.
# The flange is DH frame 6: the ISO 9409-1 mounting flange (ROS-Industrial tool0), z out of it.
name: UR5e
description: Universal Robots UR5e collaborative six-axis arm, 850 mm reach, 5 kg payload
rated_payload: 5      # kg, data sheet

# Standard DH (Formula 55): T_i = Rot(z, theta_i) Trans(0,0,d_i) Trans(a_i,0,0) Rot(x, alpha_i),
# theta_i = q_i + offset_i.
dh:
  - {a: 0, alpha: 90, d: 162.5, offset: 0}
  - {a: -425, alpha: 0, d: 0, offset: 0}
  - {a: -392.2, alpha: 0, d: 0, offset: 0}
  - {a: 0, alpha: 90, d: 133.3, offset: 0}
  - {a: 0, alpha: -90, d: 99.7, offset: 0}
  - {a: 0, alpha: 0, d: 99.6, offset: 0}

joints:
  - name: J1
    min: -360           # data sheet
    max: 360           # data sheet
    max_velocity: 180   # data sheet, deg/s
    max_acceleration: 900   # assumed
    max_jerk: 9000   # assumed
    encoder_increments: 131072   # assumed: 17-bit absolute encoder
    gear_ratio: 121   # assumed
    drive: {rated_torque: 0.773, peak_torque: 2.32, rotor_inertia: 3.09e-05, load_inertia: 1.15,
            velocity_bandwidth: 100, position_bandwidth: 20}   # assumed; load_inertia: M(home)
    link: {mass: 3.761, com: [0, -25.61, 1.93], inertia: [0.0160594, 0.0160594, 0.0137652, 0, 0, 0]}   # mass, com: UR; inertia estimated
    friction: {viscous: 5.24, coulomb: 3.74}   # assumed
    gear_efficiency: 0.8   # assumed
  - name: J2
    min: -360           # data sheet
    max: 360           # data sheet
    max_velocity: 180   # data sheet, deg/s
    max_acceleration: 900   # assumed
    max_jerk: 9000   # assumed
    encoder_increments: 131072   # assumed: 17-bit absolute encoder
    gear_ratio: 121   # assumed
    drive: {rated_torque: 1.69, peak_torque: 5.08, rotor_inertia: 6.77e-05, load_inertia: 2.21,
            velocity_bandwidth: 100, position_bandwidth: 20}   # assumed; load_inertia: M(home)
    link: {mass: 8.058, com: [212.5, 0, 113.36], inertia: [0.133234, 0.133234, 0.0238887, 0, 0, 0]}   # mass, com: UR; inertia estimated
    friction: {viscous: 11.5, coulomb: 8.19}   # assumed
    gear_efficiency: 0.8   # assumed
  - name: J3
    min: -360           # data sheet
    max: 360           # data sheet
    max_velocity: 180   # data sheet, deg/s
    max_acceleration: 900   # assumed
    max_jerk: 9000   # assumed
    encoder_increments: 131072   # assumed: 17-bit absolute encoder
    gear_ratio: 121   # assumed
    drive: {rated_torque: 0.688, peak_torque: 2.06, rotor_inertia: 2.75e-05, load_inertia: 0.812,
            velocity_bandwidth: 100, position_bandwidth: 20}   # assumed; load_inertia: M(home)
    link: {mass: 2.846, com: [150, 0, 26.5], inertia: [0.0398144, 0.0398144, 0.00666646, 0, 0, 0]}   # mass, com: UR; inertia estimated
    friction: {viscous: 4.66, coulomb: 3.33}   # assumed
    gear_efficiency: 0.8   # assumed
  - name: J4
    min: -360           # data sheet
    max: 360           # data sheet
    max_velocity: 180   # data sheet, deg/s
    max_acceleration: 900   # assumed
    max_jerk: 9000   # assumed
    encoder_increments: 131072   # assumed: 17-bit absolute encoder
    gear_ratio: 121   # assumed
    drive: {rated_torque: 0.186, peak_torque: 0.557, rotor_inertia: 7.42e-06, load_inertia: 0.0261,
            velocity_bandwidth: 120, position_bandwidth: 25}   # assumed; load_inertia: M(home)
    link: {mass: 1.37, com: [0, -1.8, 16.34], inertia: [0.00325709, 0.00325709, 0.00245695, 0, 0, 0]}   # mass, com: UR; inertia estimated
    friction: {viscous: 1.26, coulomb: 0.898}   # assumed
    gear_efficiency: 0.8   # assumed
  - name: J5
    min: -360           # data sheet
    max: 360           # data sheet
    max_velocity: 180   # data sheet, deg/s
    max_acceleration: 900   # assumed
    max_jerk: 9000   # assumed
    encoder_increments: 131072   # assumed: 17-bit absolute encoder
    gear_ratio: 121   # assumed
    drive: {rated_torque: 0.158, peak_torque: 0.475, rotor_inertia: 6.34e-06, load_inertia: 0.00635,
            velocity_bandwidth: 120, position_bandwidth: 25}   # assumed; load_inertia: M(home)
    link: {mass: 1.3, com: [0, 1.8, 16.34], inertia: [0.00199836, 0.00199836, 0.00171288, 0, 0, 0]}   # mass, com: UR; inertia estimated
    friction: {viscous: 1.07, coulomb: 0.767}   # assumed
    gear_efficiency: 0.8   # assumed
  - name: J6
    min: -360           # data sheet
    max: 360           # data sheet
    max_velocity: 180   # data sheet, deg/s
    max_acceleration: 900   # assumed
    max_jerk: 9000   # assumed
    encoder_increments: 131072   # assumed: 17-bit absolute encoder
    gear_ratio: 121   # assumed
    drive: {rated_torque: 0.0812, peak_torque: 0.243, rotor_inertia: 3.25e-06, load_inertia: 0.000334,
            velocity_bandwidth: 120, position_bandwidth: 25}   # assumed; load_inertia: M(home)
    link: {mass: 0.365, com: [0, 0, -1.159], inertia: [0.000468725, 0.000468725, 0.000333974, 0, 0, 0]}   # mass, com: UR; inertia estimated
    friction: {viscous: 0.55, coulomb: 0.393}   # assumed
    gear_efficiency: 0.8   # assumed

# Tool centre point relative to the flange, and the base relative to the world: x y z rx ry rz
# (mm, deg, RPY Z-Y-X). Default tool: none (the flange); set one per program or with TOOL.
tool: [0, 0, 0, 0, 0, 0]
base: [0, 0, 0, 0, 0, 0]

# Home position (joint degrees): the wrist not singular, inside every limit.
home: [0, -90, 90, -90, -90, 0]

# Cartesian motion limits for the planner (assumed).
max_tcp_speed: 1000   # assumed
max_tcp_acceleration: 10000   # assumed
max_tcp_jerk: 100000   # assumed
max_orientation_speed: 360   # assumed
