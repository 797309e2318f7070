# Full ROS 2 Jazzy: colcon-build the workspace and run a task with ros2 launch.
#   docker build -f docker/ros.Dockerfile -t assist:ros .
#   docker run --rm assist:ros ros2 launch assist_bringup feeding.launch.py scenario:=hand_on_AB
# Built outside this repository's CI (no Docker engine runs there).
FROM ros:jazzy-ros-base
SHELL ["/bin/bash", "-c"]
RUN apt-get update && apt-get install -y --no-install-recommends python3-pip python3-venv \
    && rm -rf /var/lib/apt/lists/*
WORKDIR /ws
COPY requirements.txt constraints.txt ./
# The ROS client libraries come from the image; only the algorithm libraries from PyPI.
RUN grep -vE '^(ros-jazzy-|colcon-)' requirements.txt > req-noros.txt \
    && pip3 install --break-system-packages --no-cache-dir -r req-noros.txt
COPY src/ src/
RUN source /opt/ros/jazzy/setup.bash && colcon build --base-paths src
# compile the numba kernels once into the image (else the first node start waits ~10 s for it)
RUN source /opt/ros/jazzy/setup.bash && source install/setup.bash \
    && python3 -c 'import assist_robot.diff_ik, assist_robot.clearance'
RUN echo 'source /ws/install/setup.bash' >> /root/.bashrc
ENTRYPOINT ["/bin/bash", "-c", "source /opt/ros/jazzy/setup.bash && source /ws/install/setup.bash && exec \"$@\"", "--"]
CMD ["ros2", "launch", "assist_bringup", "feeding.launch.py", "scenario:=moving_hand_f2"]
