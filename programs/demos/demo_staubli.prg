; demo_staubli.prg: a first program for the Staubli TX2-60 (robot file tx2_60.yaml).
; Square at 60 mm half-width, 80 mm below the home pose, with an arc on one side: joint move
; home, linear moves with blended corners (Z=), a circular move, and back home. The ROBOT line
; says which arm the points were taught on: `controller check` refuses the file on another.
; Run: controller run programs/demos/demo_staubli.prg --robot tx2_60
ROBOT tx2_60
PROGRAM demo_staubli
  MOVJ HOME VJ=30% FINE
  MOVJ A VJ=30% FINE
  MOVL B V=150mm/s Z=5mm
  MOVC ARC C V=100mm/s Z=5mm
  MOVL D V=150mm/s Z=5mm
  MOVL A V=150mm/s FINE
  MOVJ HOME VJ=30% FINE
END

POINTS
  HOME = JOINT(0, 0, 90, 0, 90, 0)
  A = CART(250.0, -40.0, 515.0, 180.0, 0.0, 180.0) CONF=FUF
  B = CART(370.0, -40.0, 515.0, 180.0, 0.0, 180.0) CONF=FUF
  ARC = CART(400.0, 20.0, 515.0, 180.0, 0.0, 180.0) CONF=FUF
  C = CART(370.0, 80.0, 515.0, 180.0, 0.0, 180.0) CONF=FUF
  D = CART(250.0, 80.0, 515.0, 180.0, 0.0, 180.0) CONF=FUF
