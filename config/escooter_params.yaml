# Parameters of the escooter_stability node: the SEAT eXS Kickscooter ES2 of
# the paper's Table 1 (hoop wheels, rigid), which are also the defaults
# embedded in the package (preset seat-exs-es2). SI units throughout.
#
# Installed to share/escooter_stability/config/ and loaded by
# launch/escooter_stability.launch.py; use it as a template for your own:
#   stability_node --ros-args --params-file my_params.yaml
# Every value can be changed at run time (ros2 param set); see the README's
# "ROS interface" section for units, ranges and the validation rules.
#
# rear_wheel.inertia / front_wheel.inertia: [] (the default) derives the wheel
# inertia from the torus (Eqs. 9-10); [Ixx, Iyy] sets it explicitly.
#
# preset: the values below override the preset's. To start from the
# Meijaard (2007) benchmark bicycle, pass -p preset:=meijaard2007-bicycle
# WITHOUT this file (or delete the model parameters from your copy).
escooter_stability:
  ros__parameters:
    preset: seat-exs-es2

    geometry.wheelbase: 0.925  # m
    geometry.steer_axis_tilt: 0.3141592653589793  # rad (pi/10)
    geometry.reference_steer_axis_tilt: 0.3141592653589793  # rad (pi/10)
    geometry.fork_offset: 0.0  # m

    rear_body.mass: 77.0  # kg
    rear_body.com: [0.406, 0.912]  # m
    rear_body.inertia: [13.54, 13.39, 1.03, -0.22]  # kg m^2

    handlebar.mass: 7.5  # kg
    # Table 1 gives G_H = (0.733, 0.696); this is that point placed on the
    # steer axis, as Eqs. 5 and 78 do.
    handlebar.com: [0.7329750894075693, 0.6959919060578744]  # m
    handlebar.inertia: [0.42, 0.63, 0.23, -0.3]  # kg m^2
    handlebar.inertia_scale: 1.0  # 1

    rear_wheel.radius: 0.096  # m
    rear_wheel.mass: 0.65  # kg
    rear_wheel.torus_aspect_ratio: 0.0  # 1
    rear_wheel.ellipse_aspect_ratio: 0.0  # 1
    rear_wheel.inertia: []  # kg m^2

    front_wheel.radius: 0.105  # m
    front_wheel.mass: 1.5  # kg
    front_wheel.torus_aspect_ratio: 0.0  # 1
    front_wheel.ellipse_aspect_ratio: 0.0  # 1
    front_wheel.inertia: []  # kg m^2

    rear_suspension.mass: 0.5  # kg
    rear_suspension.stiffness: 1202.18  # N m/rad
    rear_suspension.damping: 12.28  # N m s/rad
    rear_suspension.arm_length: 0.15  # m

    front_suspension.mass: 0.5  # kg
    front_suspension.stiffness: 122050.0  # N/m
    front_suspension.damping: 221.61  # N s/m
    front_suspension.com_offset: 0.1  # m

    suspension.enabled: false

    gravity: 9.81  # m/s^2

    # Body B from a rider model (rider.model: yeadon); unused with table.
    rider.model: table
    rider.measurements: ''
    rider.mass: 75.0  # kg
    rider.height: 0.0  # m
    rider.feet_x: 0.4  # m
    rider.feet_width: 0.1  # m
    rider.knee_flexion: 0.15  # rad
    rider.trunk_lean: 0.15  # rad
    rider.grips: [0.628, 0.19, 1.02]  # m
    deck.mass: 2.0  # kg
    deck.com: [0.4, 0.085]  # m
    deck.inertia: [0.0042, 0.042, 0.045, 0.0]  # kg m^2
    deck.top: [0.15, 0.65, 0.11]  # m
    deck.width: 0.15  # m

    # Analysis and interface
    sweep.v_min: 0.0  # m/s
    sweep.v_max: 10.0  # m/s
    sweep.step: 0.01  # m/s
    sweep.max_points: 20001  # read-only: set at start only
    speed.topic: speed
    speed.message_type: TwistStamped
    speed.reliability: best_effort
    speed.timeout: 0.0  # s
