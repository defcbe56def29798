#!/usr/bin/env bash
# Installs the Debian 12 packages proprio needs to build and test, if any is missing.
# Runs as root (or through sudo). Only Debian's archive is used.
set -euo pipefail

packages=(
  g++ cmake make pkg-config
  libeigen3-dev          # linear algebra
  libmujoco-dev          # rigid-body dynamics and, later, simulation
  libqhull-dev           # MuJoCo's CMake package names /usr/include/libqhull_r in its include path
  nlohmann-json3-dev     # meta.json, events, results
  libnlopt-cxx-dev       # DIRECT-L and BOBYQA for the contact localization
  libtinyxml2-dev        # reading users' URDFs (their limits, their collision meshes)
  libopencv-ml-dev       # learned detectors (logistic regression, trees, kNN, SVM, MLP)
  libcli11-dev           # the command line
  libgtest-dev           # tests
  libbenchmark-dev       # benchmarks
  clang libfuzzer-14-dev libclang-rt-14-dev  # the sanitizer build and the fuzz targets
  clang-format clang-tidy  # Style.ClangFormat and Style.ClangTidy
  doxygen                # the API reference (target docs) and Style.Doxygen
  liborocos-kdl-dev      # independent dynamics, used by the tests to cross-check ours
  libkdl-parser-dev      # KDL from our URDF files
  # The Python module (python/), its tests and the example's plot
  pybind11-dev python3-dev python3-numpy python3-pytest python3-matplotlib
  chromium               # a real headless browser for the HTML report's tests
  # ROS 1 (Debian's own packages): the node, its messages, bags, and roscore for its tests
  ros-core               # roscore, roslaunch, rosbag and rostopic tools
  libroscpp-dev librosbag-dev libstd-msgs-dev libsensor-msgs-dev libgeometry-msgs-dev
  libvisualization-msgs-dev
  ros-message-generation # gencpp / genpy, run at build time on apps/ros/msg
  ros-std-msgs ros-geometry-msgs  # .msg definitions the generators read
  python3-std-msgs python3-geometry-msgs python3-sensor-msgs python3-visualization-msgs  # rostopic echo
  # ROS 2 over DDS (apps/ros2): Cyclone DDS 0.10, ROS 2 Humble's middleware, its IDL compiler,
  # and yaml-cpp for ROS 2 parameter files
  cyclonedds-dev cyclonedds-tools libyaml-cpp-dev
  libzstd-dev liblz4-dev libsqlite3-dev  # ROS 2 bags: MCAP chunks (zstd, lz4), .db3 storage
)

# Node.js and npm for the tests' independent ROS 2 serializers (tests/ros2/js), from Debian
# unless a Node.js with npm is installed already (NodeSource's, for one, conflicts with Debian's).
if ! command -v npm >/dev/null 2>&1; then
  packages+=(nodejs npm)
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present" >&2
  exit 0
fi
sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
echo "install-deps: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -q >&2
$sudo apt-get install -y -q --no-install-recommends "${missing[@]}" >&2
