# Published head-supported-mass (HSM) guidance, each in its own reference frame (the names of
# design/frames.py: oc = from the occipital condyles, tragion = from the anatomical origin).
# Mass is the head-supported mass: the helmet and everything on it, not the head. The CG is
# that mass's own CG (our reading of "helmet CG"; marked where the source is ambiguous).
# verified: true only when the numbers were read in a copy of the source here.
usaf_fixed_wing:
  title: "USAF fixed-wing (ejection) limits: head-supported weight <= 5 lb, CG box about the condyles"
  source: "as quoted in Rash et al. (eds.) 2009, Helmet-Mounted Displays: Sensation, Perception and Cognition Issues, ch. 17 (Melzer, Brozoski, Letowski, Harding & Rash, Guidelines for HMD design)"
  verified: false
  checked: >-
    The numbers are the quotation this work was given of that chapter; the chapter itself could
    not be read here (only its first page). An AFRL paper (Safety 2019, 5(4):71) describes the
    1993 interim criterion as limiting the head-supported weight and the head/helmet CG
    "relative to the head's anatomical axis origin": the reference point (condyles or
    anatomical origin) and whether the CG is the helmet's or the head+helmet's are uncertain.
  frame: oc
  kind: box
  mass_max_kg: 2.2680             # 5 lb (5 × 0.45359237 kg)
  x_m: [-0.020, 0.013]            # 2.0 cm aft to 1.3 cm forward of the condyles
  z_m: [0.013, 0.038]             # 1.3 to 3.8 cm above the condyles
  digitising: "none: numbers as quoted, to the 0.1 cm and 1 lb they are given in"
# The USAARL head-supported-mass curves (McEntire & Shanahan 1998, USAARL 98-14, as reproduced
# in Rash et al. 2009 ch. 17 Fig. 17-11) are read from usaarl_hsm.yaml beside this file: a third
# party's digitisation of the published figure, not the primary report (design/guidance.py).
