# cell.yaml: how the simulated cell answers the robot's outputs (controller run / serve and the
# pendant load it from beside the programs). Format: README.md, "The cell file".
# pick_place.prg: DI[1] part at the pick position, DI[2] gripper reports closed, DO[1] gripper.
# palletise.prg:  DI[3] a part is in the gripper, DO[1] gripper closed.
initial:
  DI[2]: OFF
  DI[3]: OFF
rules:
  - pulse: DI[1]            # the conveyor brings a part to the pick position every 4 s
    every: 4s
    width: 1.5s
    start: 0.5s
  - when: DO[1] ON          # the gripper closes and reports it
    then: DI[2] ON
    after: 0.1s
  - when: DO[1] OFF
    then: DI[2] OFF
    after: 0.1s
  - when: DO[1] ON          # the feeder puts a part into the closed gripper
    then: DI[3] ON
    after: 0.4s
  - when: DO[1] OFF         # the part is released
    then: DI[3] OFF
    after: 50ms
