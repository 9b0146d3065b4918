# ABB IRB 120: ABB IRB 120-3/0.58 six-axis arm, 580 mm reach, 3 kg payload.
#
# Units in this file: millimetres and degrees (seconds for time); see sr4c.yaml for every key.
# Sources (facts carried over, the documents named):
# - geometry: opw_kinematics / py-opw-kinematics parameters of the IRB 120-3/0.58 (derived there
#   from the ROS-Industrial abb_irb120_support URDF): a1 0, a2 -70, b 0, c1 290, c2 270, c3 302,
#   c4 72 mm, offsets (0, 0, -90, 0, 0, 0) deg, signs all +;
#   the DH rows below are derived from it (controller/robot/chain_dh.py) and the closed form
#   the controller detects from them is the OPW family (`controller robot show irb120`).
# - joint ranges, maximum joint speeds, rated payload: ABB Robotics, "Product specification IRB
#   120" (3HAC035960-001): axis working range, axis max speed, payload 3 kg, weight 25 kg.
#   Rated payload 3 kg (maximum 3 kg); arm weight 25 kg.
# - inertial data: estimated (no published URDF inertials): 75 % of the arm's weight shared
#   30/30/18/12/6/4 % over links 1-6, centres of mass midway along each DH link, cylinder
#   inertias; marked estimated.
# - marked assumed: accelerations (5x the speed per second) and jerks, encoders, gears, the
#   drives (peak joint torque 2.5x the worst gravity torque with the maximum payload, or more),
#   friction (7 % / 5 % of the rated joint torque) and the Cartesian limits.
# The flange is DH frame 6: the ISO 9409-1 mounting flange (ROS-Industrial tool0), z out of it.
name: IRB 120
description: ABB IRB 120-3/0.58 six-axis arm, 580 mm reach, 3 kg payload
rated_payload: 3      # kg, data sheet

# Standard DH (Formula 55): T_i = Rot(z, theta_i) Trans(0,0,d_i) Trans(a_i,0,0) Rot(x, alpha_i),
# theta_i = q_i + offset_i.
dh:
  - {a: 0, alpha: 90, d: 290, offset: 180}
  - {a: 270, alpha: 0, d: 0, offset: 90}
  - {a: 70, alpha: -90, d: 0, offset: 0}
  - {a: 0, alpha: 90, d: 302, offset: 0}
  - {a: 0, alpha: 90, d: 0, offset: 180}
  - {a: 0, alpha: 0, d: 72, offset: 0}

joints:
  - name: J1
    min: -165           # data sheet
    max: 165           # data sheet
    max_velocity: 250   # data sheet, deg/s
    max_acceleration: 1250   # assumed
    max_jerk: 12500   # assumed
    encoder_increments: 131072   # assumed: 17-bit absolute encoder
    gear_ratio: 120   # assumed
    drive: {rated_torque: 0.44, peak_torque: 1.32, rotor_inertia: 1.76e-05, load_inertia: 0.324,
            velocity_bandwidth: 100, position_bandwidth: 20}   # assumed; load_inertia: M(home)
    link: {mass: 5.625, com: [0, -145, 0], inertia: [0.0430145, 0.0430145, 0.00718526, 0, 0, 0]}   # estimated
    friction: {viscous: 2.95, coulomb: 2.11}   # assumed
    gear_efficiency: 0.8   # assumed
  - name: J2
    min: -110           # data sheet
    max: 110           # data sheet
    max_velocity: 250   # data sheet, deg/s
    max_acceleration: 1250   # assumed
    max_jerk: 12500   # assumed
    encoder_increments: 131072   # assumed: 17-bit absolute encoder
    gear_ratio: 120   # assumed
    drive: {rated_torque: 0.943, peak_torque: 2.83, rotor_inertia: 3.77e-05, load_inertia: 1.11,
            velocity_bandwidth: 100, position_bandwidth: 20}   # assumed; load_inertia: M(home)
    link: {mass: 5.625, com: [-135, 0, 0], inertia: [0.0370819, 0.0370819, 0.00582006, 0, 0, 0]}   # estimated
    friction: {viscous: 6.34, coulomb: 4.53}   # assumed
    gear_efficiency: 0.8   # assumed
  - name: J3
    min: -110           # data sheet
    max: 70           # data sheet
    max_velocity: 250   # data sheet, deg/s
    max_acceleration: 1250   # assumed
    max_jerk: 12500   # assumed
    encoder_increments: 131072   # assumed: 17-bit absolute encoder
    gear_ratio: 120   # assumed
    drive: {rated_torque: 0.405, peak_torque: 1.21, rotor_inertia: 1.62e-05, load_inertia: 0.25,
            velocity_bandwidth: 100, position_bandwidth: 20}   # assumed; load_inertia: M(home)
    link: {mass: 3.375, com: [-35, 0, 0], inertia: [0.003219, 0.003219, 0.00275914, 0, 0, 0]}   # estimated
    friction: {viscous: 2.72, coulomb: 1.94}   # assumed
    gear_efficiency: 0.8   # assumed
  - name: J4
    min: -160           # data sheet
    max: 160           # data sheet
    max_velocity: 320   # data sheet, deg/s
    max_acceleration: 1600   # assumed
    max_jerk: 16000   # assumed
    encoder_increments: 131072   # assumed: 17-bit absolute encoder
    gear_ratio: 94   # assumed
    drive: {rated_torque: 0.239, peak_torque: 0.718, rotor_inertia: 9.58e-06, load_inertia: 0.0198,
            velocity_bandwidth: 120, position_bandwidth: 25}   # assumed; load_inertia: M(home)
    link: {mass: 2.25, com: [0, -151, 0], inertia: [0.0178049, 0.0178049, 0.00140831, 0, 0, 0]}   # estimated
    friction: {viscous: 1.26, coulomb: 0.9}   # assumed
    gear_efficiency: 0.8   # assumed
  - name: J5
    min: -120           # data sheet
    max: 120           # data sheet
    max_velocity: 320   # data sheet, deg/s
    max_acceleration: 1600   # assumed
    max_jerk: 16000   # assumed
    encoder_increments: 131072   # assumed: 17-bit absolute encoder
    gear_ratio: 94   # assumed
    drive: {rated_torque: 0.237, peak_torque: 0.711, rotor_inertia: 9.48e-06, load_inertia: 0.00202,
            velocity_bandwidth: 120, position_bandwidth: 25}   # assumed; load_inertia: M(home)
    link: {mass: 1.125, com: [0, 0, 0], inertia: [0.000603562, 0.000603562, 0.000517339, 0, 0, 0]}   # estimated
    friction: {viscous: 1.25, coulomb: 0.891}   # assumed
    gear_efficiency: 0.8   # assumed
  - name: J6
    min: -400           # data sheet
    max: 400           # data sheet
    max_velocity: 420   # data sheet, deg/s
    max_acceleration: 2100   # assumed
    max_jerk: 21000   # assumed
    encoder_increments: 131072   # assumed: 17-bit absolute encoder
    gear_ratio: 71   # assumed
    drive: {rated_torque: 0.323, peak_torque: 0.968, rotor_inertia: 1.29e-05, load_inertia: 0.00024,
            velocity_bandwidth: 120, position_bandwidth: 25}   # assumed; load_inertia: M(home)
    link: {mass: 0.75, com: [0, 0, -36], inertia: [0.000443754, 0.000443754, 0.000239509, 0, 0, 0]}   # estimated
    friction: {viscous: 1.28, coulomb: 0.917}   # assumed
    gear_efficiency: 0.8   # assumed

# Tool centre point relative to the flange, and the base relative to the world: x y z rx ry rz
# (mm, deg, RPY Z-Y-X). Default tool: none (the flange); set one per program or with TOOL.
tool: [0, 0, 0, 0, 0, 0]
base: [0, 0, 0, 0, 0, 0]

# Home position (joint degrees): the wrist not singular, inside every limit.
home: [0, 0, 0, 0, 90, 0]

# Cartesian motion limits for the planner (assumed).
max_tcp_speed: 2000   # assumed
max_tcp_acceleration: 10000   # assumed
max_tcp_jerk: 100000   # assumed
max_orientation_speed: 360   # assumed
