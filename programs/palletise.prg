; palletise.prg: parts onto a pallet in a grid of ROWS x COLS places, one layer. The pallet has its
; own frame (corner place PLACE0, rows along its x axis, columns along y): moving it means
; re-teaching PALLET only. I/O: DI[3] a part is in the gripper, DO[1] gripper closed.
PROGRAM palletise
  VAR rows = 3
  VAR cols = 4
  VAR pitch_x = 60                             ; mm between rows
  VAR pitch_y = 45                             ; mm between columns
  VAR lift = 80                                ; mm above the place on the way in and out
  VAR count = 0
  TOOL GRIPPER
  FRAME PALLET
  SET DO[1]=ON                                 ; close: the feeder puts the first part in
  MOVJ ABOVE VJ=40% Z=20mm
  FOR row = 0 TO rows - 1
    FOR col = 0 TO cols - 1
      WAIT DI[3]=ON                            ; the feeder has put a part in the gripper
      MOVL OFFS(PLACE0, row * pitch_x, col * pitch_y, lift) V=300mm/s Z=10mm
      MOVL OFFS(PLACE0, row * pitch_x, col * pitch_y, 0) V=(100 + 20 * row)mm/s FINE
      SET DO[1]=OFF                            ; release
      WAIT 0.15s
      MOVL OFFS(PLACE0, row * pitch_x, col * pitch_y, lift) V=300mm/s Z=10mm
      SET DO[1]=ON
      count = count + 1
    ENDFOR
  ENDFOR
  MOVJ ABOVE VJ=40% FINE
END

POINTS
  GRIPPER = TOOL(0, 0, 100, 0, 0, 0)
  PALLET = FRAME(300, -100, 150, 0, 0, 0)
  PLACE0 = CART(0, 0, 0, 180, 0, 0)
  ABOVE = CART(90, 70, 150, 180, 0, 0)
