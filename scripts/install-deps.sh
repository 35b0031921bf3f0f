#!/usr/bin/env bash
# Installs the Debian 12 packages afterglow builds and tests with. Idempotent: does
# nothing when every package is already installed.
set -euo pipefail
pkgs=(build-essential cmake pkg-config
      mesa-vulkan-drivers libvulkan-dev vulkan-validationlayers
      glslang-dev glslang-tools spirv-tools
      libspirv-cross-c-shared-dev  # SPIR-V reflection
      libglfw3-dev libglm-dev libtinygltf-dev libopenexr-dev nlohmann-json3-dev
      libstb-dev libgtest-dev python3 python3-jsonschema
      python3-png openexr  # independent readers of the HDR outputs' metadata (test_hdr_outputs)
      slurm-wlm munge  # the farm test's single-node Slurm (tests/farm)
      libimgui-dev xvfb xauth  # the viewer: Dear ImGui; its tests run under Xvfb
      libopencolorio-dev  # the ocio node (optional: without it the node says so)
      assimp-testmodels  # the glTF sample models the texture tests render (BoxTextured)
      ccache)  # lets the add_subdirectory package test reuse this build's objects
# The benchmark's plot also needs matplotlib.
if [ "${1:-}" = "--bench" ]; then pkgs+=(python3-matplotlib); fi
# The metrics' npm oracle test (tests/metrics) runs node and npm; neither is in a fresh
# Debian 12, and a Node from elsewhere (NodeSource) already brings its own npm.
command -v npm >/dev/null 2>&1 || pkgs+=(nodejs npm)
missing=()
for p in "${pkgs[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
echo "installing: ${missing[*]}"
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO=sudo
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
