<!--
  Ship-part corner: an orthogonal trihedron of three steel plates, the weld seams along the part's +x, +y, +z.

  Part frame: the junction of the three seams at the origin; the plates' inner faces are the planes z = 0
  (floor, x, y in [0, 0.4] m), y = 0 (wall along x) and x = 0 (wall along y), so each seam is exactly a part
  axis and is seen from inside the positive octant. Plates are 6 mm thick, extending to the negative side.
  Distinct matte shades give strong, clean gradients along the three seams.
-->
<mujoco model="trihedron">
  <asset>
    <material name="plate_floor" rgba="0.82 0.80 0.74 1" specular="0" shininess="0" reflectance="0"/>
    <material name="plate_wall_x" rgba="0.45 0.52 0.62 1" specular="0" shininess="0" reflectance="0"/>
    <material name="plate_wall_y" rgba="0.22 0.26 0.30 1" specular="0" shininess="0" reflectance="0"/>
  </asset>
  <worldbody>
    <body name="part">
      <!-- floor plate: inner face z = 0 -->
      <geom name="plate_floor" type="box" pos="0.197 0.197 -0.003" size="0.203 0.203 0.003"
            material="plate_floor"/>
      <!-- wall along the x seam: inner face y = 0 -->
      <geom name="plate_wall_x" type="box" pos="0.197 -0.003 0.197" size="0.203 0.003 0.203"
            material="plate_wall_x"/>
      <!-- wall along the y seam: inner face x = 0 -->
      <geom name="plate_wall_y" type="box" pos="-0.003 0.197 0.197" size="0.003 0.203 0.203"
            material="plate_wall_y"/>
    </body>
  </worldbody>
</mujoco>
