; cell.prg: the cell's main program: serve the table, then fill a pallet, then go home.
; It CALLs the other programs of this folder; each of them also runs on its own.
PROGRAM cell
  SPEED 80%                                  ; every move of this shift at 80 % of its speed
  CALL pick_place                            ; each program selects its own TOOL and FRAME;
  CALL palletise                             ; they end with it, SPEED 80% carries into it
  MOVJ HOME VJ=30% FINE
END

POINTS
  HOME = JOINT(0, 0, 0, 0, 30, 0)
