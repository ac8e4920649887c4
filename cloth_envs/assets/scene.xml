<!-- The one scene asset. cloth_envs.scene adds the cloth, grippers and grasp equalities with MjSpec. -->
<mujoco model="cloth_scene">
  <!-- Flex elasticity runs only under the discrete integrator; CG beat Newton on contact-heavy folds.
       Timestep and tolerance are set from SimConfig (defaults from benchmarks/physics_study.py). -->
  <option timestep="0.025" integrator="discrete" solver="CG" tolerance="1e-4" cone="pyramidal"/>
  <visual>
    <!-- No shadow map: 5-40x faster offscreen on llvmpipe, diffuse shading still shows wrinkles. -->
    <quality shadowsize="0" offsamples="0"/>
    <global offwidth="640" offheight="480"/>
    <headlight ambient="0.25 0.25 0.25" diffuse="0.35 0.35 0.35" specular="0 0 0"/>
  </visual>
  <asset>
    <material name="table_mat" rgba="0.74 0.68 0.6 1" specular="0" shininess="0"/>
  </asset>
  <worldbody>
    <!-- A low, slanted key light makes folds and wrinkles visible as diffuse shading. -->
    <light name="key" directional="true" pos="0 0 1" dir="0.35 0.45 -0.82" diffuse="0.75 0.75 0.75" specular="0 0 0" castshadow="false"/>
    <geom name="table" type="plane" size="1.5 1.5 0.05" material="table_mat" friction="1 0.005 0.0001"/>
    <!-- "main", the default (SimConfig.camera): the view every published result and trained model
         uses. It loses the lifted cloth and the grippers off the top of the image in flatten and
         place (cloth on the border in 26-41% of their expert frames; the flat cloth fills 10-19%). -->
    <camera name="main" mode="fixed" pos="0 -0.7 0.9" xyaxes="1 0 0 0 0.8 0.6" fovy="45"/>
    <!-- "wide" (camera="wide") sees the whole work (python -m benchmarks.camera_coverage): the experts carry the
         cloth and robot grippers over nearly the whole workspace box (|x|, |y| to 0.45 m, up to
         0.46 m high), so the pose was fitted to every expert frame of every task (seeds 500-519)
         at the 8 corners of the 1 cm camera jitter: 60 degrees down from the front, 2 m from the
         table (the farthest searched; 1.5 m gave 9% less cloth area), fovy for a 4 px margin at 128x128. The cloth fills
         5-12% of the pixels (mean over a task's frames; 10-19% with "main"), the flat 0.4 m cloth
         at the centre 11%; the human forearms may leave the top of the image (keeping them in view
         too would cost a quarter of the cloth's area). Not the default: the fold servo on a
         dictionary from this view scored +0.62 against +0.69 with "main" (validation seeds
         500-507), and every published result and trained model uses "main". -->
    <camera name="wide" mode="fixed" pos="0 -1.0 2.01" xyaxes="1 0 0 0 0.866 0.5" fovy="29"/>
    <!-- "top" (camera="top" or in cameras=): straight down onto the table centre; the table within
         about 0.58 m of the centre in every direction, a gripper 0.45 m up within about 0.39 m. -->
    <camera name="top" mode="fixed" pos="0 0 1.4" xyaxes="1 0 0 0 1 0" fovy="45"/>
  </worldbody>
</mujoco>
