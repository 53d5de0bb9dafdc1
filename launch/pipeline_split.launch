<launch>
  <!-- The pipeline split over two machines from one roslaunch (run it on the server, where the
       master runs): sensor_host.launch on sensor_address, server.launch on server_address (each
       empty: this machine). Both halves are separate nodelet managers, so everything between
       them crosses as serialized ROS messages over TCP: see the README for which topics and
       their bandwidth. -->
  <arg name="ns" default="livox_surveillance" doc="Namespace of all nodes and topics"/>
  <arg name="sensor_address" default="" doc="Sensor host (empty: this machine)"/>
  <arg name="server_address" default="" doc="Server (empty: this machine)"/>
  <arg name="env_loader" default="/opt/livox_surveillance/env.sh" doc="Script on each remote host that sources its workspace"/>
  <arg name="sim" default="true" doc="Simulated sensor on the sensor host; false: a live driver there"/>
  <arg name="model_path" default="" doc="Background model file on the sensor host"/>
  <arg name="gui" default="false" doc="rviz on the server"/>
  <arg name="registration" default="false" doc="Registration on the server"/>

  <include file="$(find livox_surveillance)/launch/sensor_host.launch">
    <arg name="ns" value="$(arg ns)"/>
    <arg name="address" value="$(arg sensor_address)"/>
    <arg name="env_loader" value="$(arg env_loader)"/>
    <arg name="sim" value="$(arg sim)"/>
    <arg name="model_path" value="$(arg model_path)"/>
  </include>
  <include file="$(find livox_surveillance)/launch/server.launch">
    <arg name="ns" value="$(arg ns)"/>
    <arg name="address" value="$(arg server_address)"/>
    <arg name="env_loader" value="$(arg env_loader)"/>
    <arg name="gui" value="$(arg gui)"/>
    <arg name="registration" value="$(arg registration)"/>
  </include>
</launch>
