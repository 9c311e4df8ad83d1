// Point-cloud obstacles (issue 15): the checks every cloud passes, whether it comes from a file
// or from Checker::updatePointCloud, and the optional voxel filter of the scene format.
#pragma once

#include <filesystem>
#include <string>

#include "manipcd/core/types.h"

namespace manipcd {

/// The points' axis-aligned bounds (lo > hi when there is none).
struct CloudBounds {
  double lo[3], hi[3];
};

/// Throws Error "<what>: <problem>" for a non-finite coordinate, one beyond kMaxCoordinate, or
/// more than kMaxScenePoints points (empty is allowed: a frame may see nothing). Returns the
/// bounds, found in the same pass (the index rebuild of a frame needs them: one pass fewer).
CloudBounds checkPointCloud(const PointsSoA& points, const std::string& what);
/// The checks of checkPointCloud that read no coordinate: x, y, z of one length, at most
/// kMaxScenePoints points. Throws as it does.
void checkPointCloudShape(const PointsSoA& points, const std::string& what);
/// checkPointCloud while copying `points` into `to` (resized to their size), in the same pass: the
/// frame is read once, not twice. The shape is checked (and thrown on) before `to` changes.
/// Returns false when a coordinate fails, leaving part of the new cloud in `to`: the caller
/// restores `to`, then checkPointCloud(points) throws the error naming the bad point.
bool copyPointCloud(const PointsSoA& points, PointsSoA& to, const std::string& what,
                    CloudBounds& bounds);

/// One point per occupied cell of the grid of edge `voxel` (metres, > 0) anchored at the origin:
/// the first of the cell's points in input order, so every kept point is a measured one (a
/// centroid would put points where the sensor saw none). Order of first appearance is kept.
PointsSoA voxelFilter(const PointsSoA& points, double voxel);

/// The points of a .ply, .pcd or .xyz file, parsed in the mesh reader helper (never in this
/// process) and validated as its reply. Throws Error naming `what`.
PointsSoA readPointCloudFile(const std::filesystem::path& file, const std::string& what);

}  // namespace manipcd
