# The golden robot of the generator's expectation test (codegen/tests/golden.rs):
# a base with one arm of two joints, small enough that a review can read the
# whole of its generated code (tiny.rs beside it).
name: tiny
base:
  mass: 100.0
  com: [0.0, 0.0, 0.0]
  inertia: {ixx: 10.0, iyy: 12.0, izz: 11.0, ixy: 0.0, ixz: 0.0, iyz: 0.0}
arms:
  - name: arm
    links:
      - name: shoulder
        joint: {xyz: [0.5, 0.0, 0.0], rpy: [0, 0, 0]}
        mass: 5.0
        com: [0.2, 0.0, 0.0]
        inertia: {ixx: 0.01, iyy: 0.1, izz: 0.1, ixy: 0.0, ixz: 0.0, iyz: 0.0}
      - name: elbow
        joint: {xyz: [0.4, 0.0, 0.0], rpy: [-pi/2, 0, 0]}
        mass: 3.0
        com: [0.15, 0.0, 0.0]
        inertia: {ixx: 0.01, iyy: 0.05, izz: 0.05, ixy: 0.0, ixz: 0.0, iyz: 0.0}
    tip: {xyz: [0.3, 0.0, 0.0], rpy: [0, 0, 0]}
