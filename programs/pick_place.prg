; pick_place.prg: take parts from a conveyor and put them on a table, a few cycles.
; I/O:  DI[1] part at the pick position    DO[1] gripper closed
;       DI[2] gripper reports closed        DO[2] cycle running
; Approach and retreat moves blend through their corners (Z=); the moves at the part stop
; exactly (FINE), because the gripper acts there.
PROGRAM pick_place
  VAR cycles = 3
  VAR done = 0
  TOOL GRIPPER
  SET DO[2]=ON
  MOVJ HOME VJ=30% FINE
  WHILE done < cycles
    MOVJ PICK_UP VJ=50% Z=20mm
    WAIT DI[1]=ON TIMEOUT=10s                ; a part arrives
    IF TIMEDOUT THEN
      SET DO[2]=OFF                          ; no part: stop the cycle
      done = cycles
    ELSE
      MOVL PICK V=200mm/s FINE
      SET DO[1]=ON                           ; close the gripper
      WAIT DI[2]=ON TIMEOUT=2s
      WAIT 0.2s
      MOVL PICK_UP V=400mm/s Z=20mm
      MOVJ PLACE_UP VJ=60% Z=30mm
      MOVL PLACE V=200mm/s FINE
      SET DO[1]=OFF                          ; open the gripper
      WAIT 0.2s
      MOVL PLACE_UP V=400mm/s Z=20mm
      done = done + 1
    ENDIF
  ENDWHILE
  MOVJ HOME VJ=30% FINE
  SET DO[2]=OFF
END

POINTS
  GRIPPER = TOOL(0, 0, 100, 0, 0, 0)
  HOME = JOINT(0, 0, 0, 0, 30, 0)
  PICK_UP = CART(380, -220, 300, 180, 0, 0)
  PICK = CART(380, -220, 200, 180, 0, 0)
  PLACE_UP = CART(380, 220, 320, 180, 0, 90)
  PLACE = CART(380, 220, 220, 180, 0, 90)
