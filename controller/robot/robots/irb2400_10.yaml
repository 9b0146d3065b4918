# ABB IRB 2400/10: ABB IRB 2400/10 six-axis arm, 1.55 m reach, 12 kg payload.
#
# Units in this file: millimetres and degrees (seconds for time); see sr4c.yaml for every key.
# Sources (facts carried over, the documents named):
# - geometry: opw_kinematics parameters of the IRB 2400/10 (its example set, and Brandstoetter
#   et al. 2014): a1 100, a2 -135, b 0, c1 615, c2 705, c3 755, c4 85 mm, offsets (0, 0, -90, 0,
#   0, 0) deg, signs all +;
#   the DH rows below are derived from it (controller/robot/chain_dh.py) and the closed form
#   the controller detects from them is the OPW family (`controller robot show irb2400_10`).
# - joint ranges, maximum joint speeds, rated payload: ABB Robotics, "Product specification IRB
#   2400" (IRB 2400/10: axis working range, axis max speed, handling capacity 12 kg, weight 380
#   kg).
#   Rated payload 12 kg (maximum 12 kg); arm weight 380 kg.
# - inertial data: estimated (no published URDF inertials): 75 % of the arm's weight shared
#   30/30/18/12/6/4 % over links 1-6, centres of mass midway along each DH link, cylinder
#   inertias; marked estimated.
# - marked assumed: accelerations (5x the speed per second) and jerks, encoders, gears, the
#   drives (peak joint torque 2.5x the worst gravity torque with the maximum payload, or more),
#   friction (7 % / 5 % of the rated joint torque) and the Cartesian limits.
# The flange is DH frame 6: the ISO 9409-1 mounting flange (ROS-Industrial tool0), z out of it.
name: IRB 2400/10
description: ABB IRB 2400/10 six-axis arm, 1.55 m reach, 12 kg payload
rated_payload: 12      # kg, data sheet

# Standard DH (Formula 55): T_i = Rot(z, theta_i) Trans(0,0,d_i) Trans(a_i,0,0) Rot(x, alpha_i),
# theta_i = q_i + offset_i.
dh:
  - {a: 100, alpha: -90, d: 615, offset: 0}
  - {a: 705, alpha: 0, d: 0, offset: -90}
  - {a: 135, alpha: -90, d: 0, offset: 0}
  - {a: 0, alpha: 90, d: 755, offset: 0}
  - {a: 0, alpha: 90, d: 0, offset: 180}
  - {a: 0, alpha: 0, d: 85, offset: 0}

joints:
  - name: J1
    min: -180           # data sheet
    max: 180           # data sheet
    max_velocity: 150   # data sheet, deg/s
    max_acceleration: 750   # assumed
    max_jerk: 7500   # assumed
    encoder_increments: 131072   # assumed: 17-bit absolute encoder
    gear_ratio: 121   # assumed
    drive: {rated_torque: 14.1, peak_torque: 42.3, rotor_inertia: 0.000563, load_inertia: 39.1,
            velocity_bandwidth: 100, position_bandwidth: 20}   # assumed; load_inertia: M(home)
    link: {mass: 85.5, com: [-50, 307.5, 0], inertia: [3.06775, 3.06775, 0.603288, 0, 0, 0]}   # estimated
    friction: {viscous: 95.4, coulomb: 68.2}   # assumed
    gear_efficiency: 0.8   # assumed
  - name: J2
    min: -100           # data sheet
    max: 110           # data sheet
    max_velocity: 150   # data sheet, deg/s
    max_acceleration: 750   # assumed
    max_jerk: 7500   # assumed
    encoder_increments: 131072   # assumed: 17-bit absolute encoder
    gear_ratio: 121   # assumed
    drive: {rated_torque: 25.6, peak_torque: 76.7, rotor_inertia: 0.00102, load_inertia: 107,
            velocity_bandwidth: 100, position_bandwidth: 20}   # assumed; load_inertia: M(home)
    link: {mass: 85.5, com: [-352.5, 0, 0], inertia: [3.78563, 3.78563, 0.488663, 0, 0, 0]}   # estimated
    friction: {viscous: 173, coulomb: 124}   # assumed
    gear_efficiency: 0.8   # assumed
  - name: J3
    min: -60           # data sheet
    max: 65           # data sheet
    max_velocity: 150   # data sheet, deg/s
    max_acceleration: 750   # assumed
    max_jerk: 7500   # assumed
    encoder_increments: 131072   # assumed: 17-bit absolute encoder
    gear_ratio: 121   # assumed
    drive: {rated_torque: 6.44, peak_torque: 19.3, rotor_inertia: 0.000258, load_inertia: 22.8,
            velocity_bandwidth: 100, position_bandwidth: 20}   # assumed; load_inertia: M(home)
    link: {mass: 51.3, com: [-67.5, 0, 0], inertia: [0.270273, 0.270273, 0.231663, 0, 0, 0]}   # estimated
    friction: {viscous: 43.6, coulomb: 31.2}   # assumed
    gear_efficiency: 0.8   # assumed
  - name: J4
    min: -200           # data sheet
    max: 200           # data sheet
    max_velocity: 360   # data sheet, deg/s
    max_acceleration: 1800   # assumed
    max_jerk: 18000   # assumed
    encoder_increments: 131072   # assumed: 17-bit absolute encoder
    gear_ratio: 83   # assumed
    drive: {rated_torque: 0.965, peak_torque: 2.9, rotor_inertia: 3.86e-05, load_inertia: 1.78,
            velocity_bandwidth: 120, position_bandwidth: 25}   # assumed; load_inertia: M(home)
    link: {mass: 34.2, com: [0, -377.5, 0], inertia: [1.68369, 1.68369, 0.118244, 0, 0, 0]}   # estimated
    friction: {viscous: 4.49, coulomb: 3.21}   # assumed
    gear_efficiency: 0.8   # assumed
  - name: J5
    min: -120           # data sheet
    max: 120           # data sheet
    max_velocity: 360   # data sheet, deg/s
    max_acceleration: 1800   # assumed
    max_jerk: 18000   # assumed
    encoder_increments: 131072   # assumed: 17-bit absolute encoder
    gear_ratio: 83   # assumed
    drive: {rated_torque: 0.57, peak_torque: 1.71, rotor_inertia: 2.28e-05, load_inertia: 0.0947,
            velocity_bandwidth: 120, position_bandwidth: 25}   # assumed; load_inertia: M(home)
    link: {mass: 17.1, com: [0, 0, 0], inertia: [0.0506762, 0.0506762, 0.0434367, 0, 0, 0]}   # estimated
    friction: {viscous: 2.65, coulomb: 1.89}   # assumed
    gear_efficiency: 0.8   # assumed
  - name: J6
    min: -400           # data sheet
    max: 400           # data sheet
    max_velocity: 450   # data sheet, deg/s
    max_acceleration: 2250   # assumed
    max_jerk: 22500   # assumed
    encoder_increments: 131072   # assumed: 17-bit absolute encoder
    gear_ratio: 67   # assumed
    drive: {rated_torque: 0.374, peak_torque: 1.12, rotor_inertia: 1.49e-05, load_inertia: 0.0201,
            velocity_bandwidth: 120, position_bandwidth: 25}   # assumed; load_inertia: M(home)
    link: {mass: 11.4, com: [0, 0, -42.5], inertia: [0.0234612, 0.0234612, 0.0201096, 0, 0, 0]}   # estimated
    friction: {viscous: 1.4, coulomb: 1}   # assumed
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
