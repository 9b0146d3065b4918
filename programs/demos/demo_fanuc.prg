; demo_fanuc.prg: a first program for the FANUC LR Mate 200iD/7L (robot file lrmate200id7l.yaml).
; Square at 60 mm half-width, 80 mm below the home pose, with an arc on one side: joint move
; home, linear moves with blended corners (Z=), a circular move, and back home. The ROBOT line
; says which arm the points were taught on: `controller check` refuses the file on another.
; Run: controller run programs/demos/demo_fanuc.prg --robot lrmate200id7l
ROBOT lrmate200id7l
PROGRAM demo_fanuc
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
  A = CART(410.0, -60.0, 645.0, 180.0, 0.0, -0.0) CONF=FUN
  B = CART(530.0, -60.0, 645.0, 180.0, 0.0, -0.0) CONF=FUN
  ARC = CART(560.0, -0.0, 645.0, 180.0, 0.0, -0.0) CONF=FUN
  C = CART(530.0, 60.0, 645.0, 180.0, 0.0, -0.0) CONF=FUN
  D = CART(410.0, 60.0, 645.0, 180.0, 0.0, -0.0) CONF=FUN
