# lirl15_cell.yaml with the post under the carry path 20 cm taller, up to
# z = 0.45: carried along the line from the pick to the place, the part
# runs into it (the program collides; the check must say so).
#
# Frames: every object in base_link (the robot's base, on the pedestal);
# z up. The table's top is at z = 0.03, where the part stands: the tool
# grips the part (5.5 cm tall) 1.5 cm below tool0 at z = 0.10.
units: {length: m, angle: deg}
objects:
  - name: floor
    half_space: {}                          # everything below z = -0.72
    position: [0, 0, -0.72]
  - name: pedestal                          # the arm stands on it
    cylinder: {radius: 0.22, length: 0.72}
    position: [0, 0, -0.36]
    touch_links: [base_link]
  - name: table                             # under the pick and the place, along the line between them
    box: {size: [1.7, 0.5, 0.04]}
    position: [0.6, 0.25, 0.01]
    rpy: [0, 0, 118.61]
  - name: fixture                           # an L-shaped stop; its inner corner locates the part (5 mm gaps)
    mesh: {file: package://lirl15/meshes/scene/fixture.stl}
    position: [0.84, -0.36, 0.03]
  - name: part                              # what the program carries from the grip to the release
    box: {size: [0.05, 0.05, 0.055]}
    position: [0.9, -0.3, 0.0575]
    touch_links: [table]                    # it stands on the table, and is put down on it
  - name: post
    cylinder: {radius: 0.03, length: 0.42}  # from the table's top up to z = 0.45
    position: [0.6, 0.25, 0.24]             # on the line from (0.9, -0.3) to (0.3, 0.8)
