# Tolerance sets for the upper neck (occipital condyle) and the spine (DRI). SI units.
# Every number carries its source. Choose a set with the config key injury.tolerance_set.
fmvss208_h3_50m:
  title: "FMVSS 208 Hybrid III 50th male (automotive)"
  nij_intercepts:            # Nij = Fz/Fzc + My/Myc (49 CFR 571.208 S6.6, in-position 50th male)
    tension: 6806.0          # N
    compression: 6160.0      # N
    flexion: 310.0           # N·m
    extension: 135.0         # N·m
  nij_limit: 1.0             # 49 CFR 571.208 S6.6(a)
  axial_limits:              # peak upper-neck force limits, 49 CFR 571.208 S6.6(b)
    tension: 4170.0          # N
    compression: 4000.0      # N
  moment_limits:             # no separate moment limit in FMVSS 208: the Nij intercepts are the
    flexion: 310.0           # pure-moment capacity (Nij = 1 at zero axial force)
    extension: 135.0
  shear_limit: 3100.0        # N, Euro NCAP upper-neck shear Fx (lower performance limit, 0 ms)
  dri_limit: 18.0            # ≈5 % spinal injury risk (SPEC §5; Brinkley & Shaffer, AGARD)
  risk: null
aviation_parr2013:
  title: "Aviation / ejection: FMVSS 208 intercepts with the Parr et al. 2013 modified Nij risk"
  nij_intercepts: {tension: 6806.0, compression: 6160.0, flexion: 310.0, extension: 135.0}
  nij_limit: 1.0
  axial_limits: {tension: 4170.0, compression: 4000.0}
  moment_limits: {flexion: 310.0, extension: 135.0}
  shear_limit: 3100.0
  dri_limit: 18.0
  risk:                      # Parr, Miller, Pellettiere, Erich (2013), modified Nij for aviation:
    name: "P(AIS2+) = 1 / (1 + exp(a - b·Nij))"
    a: 5.2545
    b: 4.1
