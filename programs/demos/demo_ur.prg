; demo_ur.prg: a first program for the Universal Robots UR5e (robot file ur5e.yaml).
; Square at 60 mm half-width, 80 mm below the home pose, with an arc on one side: joint move
; home, linear moves with blended corners (Z=), a circular move, and back home. The ROBOT line
; says which arm the points were taught on: `controller check` refuses the file on another.
; Run: controller run programs/demos/demo_ur.prg --robot ur5e
ROBOT ur5e
PROGRAM demo_ur
  MOVJ HOME VJ=30% FINE
  MOVJ A VJ=30% FINE
  MOVL B V=150mm/s Z=5mm
  MOVC ARC C V=100mm/s Z=5mm
  MOVL D V=150mm/s Z=5mm
  MOVL A V=150mm/s FINE
  MOVJ HOME VJ=30% FINE
END

POINTS
  HOME = JOINT(0, -90, 90, -90, -90, 0)
  A = CART(-551.9, -193.3, 407.9, 180.0, 0.0, 90.0) CONF=BUF
  B = CART(-431.9, -193.3, 407.9, 180.0, 0.0, 90.0) CONF=BUF
  ARC = CART(-401.9, -133.3, 407.9, 180.0, 0.0, 90.0) CONF=BUF
  C = CART(-431.9, -73.3, 407.9, 180.0, 0.0, 90.0) CONF=BUF
  D = CART(-551.9, -73.3, 407.9, 180.0, 0.0, 90.0) CONF=BUF
