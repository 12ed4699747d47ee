# USAARL head-supported mass (HSM) curves, as published in Rash, C. E. et al. (eds.) 2009,
# "Helmet-Mounted Displays: Sensation, Perception and Cognition Issues", US Army Aeromedical
# Research Laboratory, ch. 17 "Guidelines for HMD design" (Melzer, Brozoski, Letowski),
# Fig. 17-11, p. 830, which reproduces McEntire & Shanahan 1998, USAARL Report 98-14.
#
# A THIRD PARTY'S DIGITISATION OF THE PUBLISHED FIGURE, NOT THE PRIMARY REPORT. The book prints
# the curves as a figure, not as numbers; the points below were read off that figure by a third
# party (300 dpi render of the PDF page, axis frame located by pixel counts, curve centre per
# column); their stated reading accuracy is about ±3 mm and ±0.1 kg. USAARL 98-14 itself was
# not read. design/guidance.py says so wherever the curves are shown (envelope.json, figures).
#
# Frame: distances from the tragion notch (the cartilage flap in front of the ear), mm;
# longitudinal = forward (+) / aft (−); vertical = up (+). Mass = head-worn (added) mass, kg.
source: "Rash et al. 2009, ch. 17, Fig. 17-11 (p. 830), reproducing McEntire & Shanahan 1998, USAARL Report 98-14"
digitising: "a third party's digitisation of the published figure (not the primary report): ±3 mm, ±0.1 kg"
frame: tragion
longitudinal:          # allowable mass vs longitudinal CM location ("Acceptable Region" below the curve)
  left_boundary_mm: -20            # vertical boundary: no points aft of -20 mm
  right_boundary_mm: 94            # the plotted curve ends near +94..95 mm
  points_mm_kg:                    # (longitudinal distance mm, allowed mass kg)
    - [-20, 2.50]
    - [17, 2.50]                   # knee about +16..17 mm
    - [20, 2.27]
    - [25, 2.03]
    - [30, 1.81]
    - [40, 1.53]
    - [50, 1.31]
    - [60, 1.14]
    - [80, 0.92]
    - [90, 0.84]
    - [94, 0.80]
vertical:              # maximum vertical CM location vs head-worn mass ("Accepted Injury Risk" below)
  points_kg_mm:                    # (mass kg, max vertical distance above tragion mm)
    - [0.0, 52]
    - [1.75, 52]                   # flat at about 52 mm up to about 1.75 kg
    - [2.0, 30]
    - [2.5, 0]                     # linear fall to 0 mm at 2.5 kg
  ectocanthus_reference_mm: 15     # a reference line drawn on the figure
