<?xml version="1.0"?>
<robot name="arm2">
  <link name="base_link"/>
  <link name="floating_piece"/>
</robot>
