# Computed-torque PID of the arms (servicebot/skills/arm_control.py): a = qdd_d + Kp e + Ki sum(e) dt + Kd de,
# tau = G(q) + M(q) a, with Kp = w^2, Kd = 2 w (both poles at -w), Ki = Kp w / integral_ratio.
# w dt = 0.083 at 240 Hz: far inside the sampled-loop stability limit (2); the integral takes up a held
# object's weight and contact forces. integral_limit and max_acceleration in rad/s^2.
bandwidth: 20.0
integral_ratio: 10.0
integral_limit: 2000.0
max_acceleration: 5000.0
