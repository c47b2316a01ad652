# Crossing: a busy city intersection (the paper's Section 5.2.2, 8 agents).
# Two 10 m roads cross at the origin (road along X: |z| < 5; road along Z: |x| < 5). Sidewalks
# run from the kerb (|x| or |z| = 5) to the building line at 9.5 m; a zebra crossing spans each
# arm just outside the junction. Buildings stand on the four corner blocks. The participant
# stands on the north-east corner looking across the junction to the south-west, so most of
# the walking (crossings and the west / south sidewalks) is in front of them.
# Units: metres; points are (x, z) on the ground, Y is up.
id: crossing
name: Crossing
description: City intersection with buildings on four corners; pedestrians cross on zebras.
extent: {x: [-30, 30], z: [-30, 30]}
ground_color: [0.30, 0.30, 0.32]          # asphalt
sky_color: [0.62, 0.75, 0.90]
duration_s: 30

participant:
  position: [8.6, 8.6]
  eye_height: 1.65
  look_at: [-4.0, -4.0]

surfaces:                                  # flat markings (drawn only; agents ignore them)
  - {kind: sidewalk, color: [0.62, 0.61, 0.58], polygon: [[5, 5], [30, 5], [30, 30], [5, 30]]}
  - {kind: sidewalk, color: [0.62, 0.61, 0.58], polygon: [[-30, 5], [-5, 5], [-5, 30], [-30, 30]]}
  - {kind: sidewalk, color: [0.62, 0.61, 0.58], polygon: [[-30, -30], [-5, -30], [-5, -5], [-30, -5]]}
  - {kind: sidewalk, color: [0.62, 0.61, 0.58], polygon: [[5, -30], [30, -30], [30, -5], [5, -5]]}
  - {kind: crosswalk, color: [0.90, 0.90, 0.88], polygon: [[-5, 5.6], [5, 5.6], [5, 7.9], [-5, 7.9]]}
  - {kind: crosswalk, color: [0.90, 0.90, 0.88], polygon: [[-5, -7.9], [5, -7.9], [5, -5.6], [-5, -5.6]]}
  - {kind: crosswalk, color: [0.90, 0.90, 0.88], polygon: [[5.6, -5], [7.9, -5], [7.9, 5], [5.6, 5]]}
  - {kind: crosswalk, color: [0.90, 0.90, 0.88], polygon: [[-7.9, -5], [-5.6, -5], [-5.6, 5], [-7.9, 5]]}
  - {kind: marking, color: [0.85, 0.75, 0.20], polygon: [[-30, -0.08], [-9, -0.08], [-9, 0.08], [-30, 0.08]]}
  - {kind: marking, color: [0.85, 0.75, 0.20], polygon: [[9, -0.08], [30, -0.08], [30, 0.08], [9, 0.08]]}
  - {kind: marking, color: [0.85, 0.75, 0.20], polygon: [[-0.08, -30], [0.08, -30], [0.08, -9], [-0.08, -9]]}
  - {kind: marking, color: [0.85, 0.75, 0.20], polygon: [[-0.08, 9], [0.08, 9], [0.08, 30], [-0.08, 30]]}

obstacles:
  # north-east block (behind the participant)
  - {kind: building, height: 18, color: [0.70, 0.62, 0.52], polygon: [[9.5, 9.5], [18, 9.5], [18, 29], [9.5, 29]]}
  - {kind: building, height: 11, color: [0.60, 0.64, 0.70], polygon: [[18.5, 9.5], [29, 9.5], [29, 21], [18.5, 21]]}
  # north-west block
  - {kind: building, height: 24, color: [0.55, 0.58, 0.63], polygon: [[-29, 9.5], [-9.5, 9.5], [-9.5, 20], [-29, 20]]}
  - {kind: building, height: 9, color: [0.76, 0.70, 0.60], polygon: [[-20, 20.5], [-9.5, 20.5], [-9.5, 29], [-20, 29]]}
  # south-west block (in front of the participant)
  - {kind: building, height: 15, color: [0.68, 0.52, 0.45], polygon: [[-18, -29], [-9.5, -29], [-9.5, -9.5], [-18, -9.5]]}
  - {kind: building, height: 21, color: [0.74, 0.74, 0.72], polygon: [[-29, -22], [-18.5, -22], [-18.5, -9.5], [-29, -9.5]]}
  # south-east block
  - {kind: building, height: 13, color: [0.58, 0.66, 0.60], polygon: [[9.5, -20], [29, -20], [29, -9.5], [9.5, -9.5]]}
  - {kind: building, height: 7, color: [0.80, 0.72, 0.56], polygon: [[9.5, -29], [21, -29], [21, -20.5], [9.5, -20.5]]}
  # cars parked at the kerbs (length 4.5 m, width 1.9 m)
  - {kind: car, height: 1.5, color: [0.15, 0.25, 0.55], polygon: [[14, -4.6], [18.5, -4.6], [18.5, -2.7], [14, -2.7]]}
  - {kind: car, height: 1.5, color: [0.75, 0.75, 0.78], polygon: [[20, -4.6], [24.5, -4.6], [24.5, -2.7], [20, -2.7]]}
  - {kind: car, height: 1.5, color: [0.55, 0.10, 0.10], polygon: [[-24, 2.7], [-19.5, 2.7], [-19.5, 4.6], [-24, 4.6]]}
  - {kind: car, height: 1.6, color: [0.20, 0.20, 0.22], polygon: [[-4.6, -22], [-2.7, -22], [-2.7, -17.5], [-4.6, -17.5]]}

props:
  - {kind: lamp, position: [5.3, 13], height: 5}
  - {kind: lamp, position: [-5.3, 13], height: 5}
  - {kind: lamp, position: [5.3, -13], height: 5}
  - {kind: lamp, position: [-5.3, -13], height: 5}
  - {kind: lamp, position: [13, 5.3], height: 5}
  - {kind: lamp, position: [-13, 5.3], height: 5}
  - {kind: lamp, position: [13, -5.3], height: 5}
  - {kind: lamp, position: [-13, -5.3], height: 5}
  - {kind: sign, position: [5.25, 5.25], height: 3, radius: 0.3, color: [0.15, 0.55, 0.20]}
  - {kind: sign, position: [-5.25, 5.25], height: 3, radius: 0.3, color: [0.15, 0.55, 0.20]}
  - {kind: sign, position: [-5.25, -5.25], height: 3, radius: 0.3, color: [0.15, 0.55, 0.20]}
  - {kind: sign, position: [5.25, -5.25], height: 3, radius: 0.3, color: [0.15, 0.55, 0.20]}
  - {kind: tree, position: [-9.0, -16], height: 4, radius: 0.8}
  - {kind: tree, position: [-16, -9.0], height: 4, radius: 0.8}
  - {kind: tree, position: [-16, 9.0], height: 4, radius: 0.8}
  - {kind: tree, position: [16, -9.0], height: 4, radius: 0.8}
  - {kind: bollard, position: [5.2, 7.9], height: 0.9, radius: 0.1}
  - {kind: bollard, position: [7.9, 5.2], height: 0.9, radius: 0.1}

spawn:                                     # the four corners (the participant's one smaller)
  - {x: [5.6, 7.6], z: [5.6, 7.6]}
  - {x: [-9.0, -5.6], z: [5.6, 9.0]}
  - {x: [-9.0, -5.6], z: [-9.0, -5.6]}
  - {x: [5.6, 9.0], z: [-9.0, -5.6]}

routes:                                    # agent k walks route k % 4 (two agents each)
  # round the junction anticlockwise on the inner lane of the zebras
  - [[6.4, 6.4], [-6.4, 6.4], [-6.4, -6.4], [6.4, -6.4]]
  # round the junction clockwise on the outer lane
  - [[7.4, 7.4], [7.4, -7.4], [-7.4, -7.4], [-7.4, 7.4]]
  # across the north arm, down the west street's north sidewalk and back
  - [[6.4, 6.4], [-6.4, 6.4], [-25, 6.4], [-25, 7.6], [-7.6, 7.6], [7.0, 7.0]]
  # across the east arm, down the south street's east sidewalk and back
  - [[6.4, 6.4], [6.4, -6.4], [6.4, -25], [7.6, -25], [7.6, -7.6], [7.0, 7.0]]
