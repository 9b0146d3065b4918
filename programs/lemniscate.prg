; lemniscate.prg: the seed paper's experiment (Section 5, Table 2).
; Nine taught points on Bernoulli's lemniscate in the plane x = 420 mm, centred at
; (y, z) = (0, 715) mm, half-width 100 mm; the tool turns from ry = 0 to ry = 90 deg on the way.
; One MOVS draws a single NURBS curve through all of them, without stopping at any.
PROGRAM lemniscate
  MOVJ START VJ=20% FINE                   ; to P1's pose, in joint space
  MOVS P1 P2 P3 P4 P5 P6 P7 P8 P9 V=100mm/s FINE
  WAIT 0.5s
  SET DO[1]=ON                             ; signal: figure done
END

; Cartesian values: mm and degrees (RPY Z-Y-X). Joint values: degrees, as printed in Table 2.
; P2's printed joint row is a misprint (about 3 mm off its pose), so P2 keeps only its pose,
; in the configuration the path runs in (front up flip: shoulder front, elbow up, wrist flipped).
POINTS
  ; Table 2's joint row of P1 is in the back configuration (BUF), from which the figure would
  ; take joint 1 across its -180 deg limit; START is P1's pose in the front configuration,
  ; from which the whole figure is reachable.
  START = CART(420, 100, 715, 0, 0, 0) CONF=FUF
  P1 = CART(420, 100, 715, 0, 0, 0) JOINT(-166.61, 29.83, 129.9, 0, 20.27, -103.39)
  P2 = CART(420, 61.74, 750.4, 0, 11.25, -11.25) CONF=FUF
  P3 = CART(420, 0, 715, 0, 22.52, -22.49) JOINT(-178.5, 22.16, 139.94, 11.4, 38.08, -119.42)
  P4 = CART(420, -61.74, 679.6, 0, 33.78, -33.81) JOINT(174.1, 20.81, 147, 20.16, 40.97, -127.3)
  P5 = CART(420, -100, 715, 0, 44.96, -45.01) JOINT(-9.58, -6.1, -2.61, -152.5, 27.52, -130.24)
  P6 = CART(420, -61.74, 750.4, 0, 56.19, -56.3) JOINT(-1.97, -6.87, 6.63, 50.4, 151.17, 21.98)
  P7 = CART(420, 0, 715, 0, 67.52, -67.45) JOINT(-171.4, 24.37, 129.94, 74.54, 21.5, 160.05)
  P8 = CART(420, 61.74, 679.6, 0, 78.72, -78.81) JOINT(-162.39, 79.05, 27.91, 80.56, 8.92, 107.07)
  P9 = CART(420, 100, 715, 0, 90, -90) JOINT(-157.96, 43.32, 94.59, 74.82, -16.17, 135.74)
