; demo_yaskawa.prg: a first program for the Yaskawa Motoman GP8 (robot file gp8.yaml).
; Square at 60 mm half-width, 80 mm below the home pose, with an arc on one side: joint move
; home, linear moves with blended corners (Z=), a circular move, and back home. The ROBOT line
; says which arm the points were taught on: `controller check` refuses the file on another.
; Run: controller run programs/demos/demo_yaskawa.prg --robot gp8
ROBOT gp8
PROGRAM demo_yaskawa
  MOVJ HOME VJ=30% FINE
  MOVJ A VJ=30% FINE
  MOVL B V=150mm/s Z=5mm
  MOVC ARC C V=100mm/s Z=5mm
  MOVL D V=150mm/s Z=5mm
  MOVL A V=150mm/s FINE
  MOVJ HOME VJ=30% FINE
END

POINTS
  HOME = JOINT(0, 0, 0, 0, -90, 0)
  A = CART(320.0, -60.0, 555.0, 180.0, 0.0, -0.0) CONF=FUN
  B = CART(440.0, -60.0, 555.0, 180.0, 0.0, -0.0) CONF=FUN
  ARC = CART(470.0, -0.0, 555.0, 180.0, 0.0, -0.0) CONF=FUN
  C = CART(440.0, 60.0, 555.0, 180.0, 0.0, -0.0) CONF=FUN
  D = CART(320.0, 60.0, 555.0, 180.0, 0.0, -0.0) CONF=FUN
