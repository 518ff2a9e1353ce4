// Internal: the mean distance of a record to its k nearest neighbours, exactly (a grid query)
// or bounded from above cell by cell (no query), for the outlier rules.
#pragma once

#include <cstddef>
#include <vector>

#include "crust/grid/disk_grid.hpp"

namespace crust::neighbourhood {

/// Mean distance of record r to its k nearest other records.
double mean_neighbour_distance(const DiskGrid& g, std::size_t r, std::size_t k);

/// For every record an upper bound of mean_neighbour_distance: the mean distance to its k
/// nearest among the records of its own cell (at most `cell_sample` of them, evenly picked);
/// infinity when the cell has fewer than k others. No grid query: one pass over the cells,
/// in parallel.
std::vector<float> cell_distance_bounds(const DiskGrid& g, std::size_t k, std::size_t cell_sample = 512);

/// The records whose cell_distance_bounds is above `floor`, in record order.
std::vector<std::size_t> bounded_above(const DiskGrid& g, std::size_t k, double floor);

}  // namespace crust::neighbourhood
