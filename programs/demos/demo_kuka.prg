; demo_kuka.prg: a first program for the KUKA KR 6 R700 sixx (robot file kr6_r700.yaml).
; Square at 60 mm half-width, 80 mm below the home pose, with an arc on one side: joint move
; home, linear moves with blended corners (Z=), a circular move, and back home. The ROBOT line
; says which arm the points were taught on: `controller check` refuses the file on another.
; Run: controller run programs/demos/demo_kuka.prg --robot kr6_r700
ROBOT kr6_r700
PROGRAM demo_kuka
  MOVJ HOME VJ=30% FINE
  MOVJ A VJ=30% FINE
  MOVL B V=150mm/s Z=5mm
  MOVC ARC C V=100mm/s Z=5mm
  MOVL D V=150mm/s Z=5mm
  MOVL A V=150mm/s FINE
  MOVJ HOME VJ=30% FINE
END

POINTS
  HOME = JOINT(0, -90, 90, 0, 90, 0)
  A = CART(330.0, -60.0, 590.0, 180.0, 0.0, 180.0) CONF=FUF
  B = CART(450.0, -60.0, 590.0, 180.0, 0.0, 180.0) CONF=FUF
  ARC = CART(480.0, -0.0, 590.0, 180.0, 0.0, 180.0) CONF=FUF
  C = CART(450.0, 60.0, 590.0, 180.0, 0.0, 180.0) CONF=FUF
  D = CART(330.0, 60.0, 590.0, 180.0, 0.0, 180.0) CONF=FUF
