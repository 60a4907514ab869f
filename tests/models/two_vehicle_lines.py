"""The published two-vehicle case the two-vehicle tests share: Munyazikwiye et al.
2017a's Caravan (bullet) into a Neon (target) and their piecewise lines (the
bullet's damping 42 kN s/m at rest, 3.1 kN s/m at 11.7 m/s)."""

M1, M2 = 2059.5, 1378.0          # bullet, target, kg
V1, V2 = 56.5 / 3.6, 55.9 / 3.6  # each car's speed toward the other, m/s
PW = {"bk1": 1.3e5, "bk2": 2.5e5, "bk3": 1.5e5, "bk4": 6.5e5, "bx1": 0.3, "bx2": 0.6,
      "bx3": 0.9, "bc1": 4.2e4, "bc2": 1.8e4, "bc3": 3.1e3, "bc4": 2.7e3, "bv1": 10.6,
      "bv2": 11.7, "bv3": 31.2,
      "tk1": 1.5e4, "tk2": 3.5e4, "tk3": 4.2e5, "tk4": 5.2e5, "tx1": 0.3, "tx2": 0.6,
      "tx3": 0.9, "tc1": 6.4e5, "tc2": 7.4e4, "tc3": 3.3e3, "tc4": 860.0, "tv1": 1.9,
      "tv2": 14.7, "tv3": 31.2}
