#pragma once
// Projection of a gridded velocity field onto a discretely divergence-free one before
// transport (Helmholtz-Hodge, docs/method.md §3): solve Div Grad φ = Div u with ∂φ/∂n = 0 on the
// grid's boundary and replace u by u − Grad φ. Uniform grids with walls on every axis; the
// Poisson problem is solved exactly (not iteratively) with cosine transforms by FFTW, which
// stays inside src/core/projection.cpp (library partrans_projection).
//
// Discrete operators. u lives on the nodes (`values[node * D + c]`, x fastest, as a Snapshot),
// φ and Div u at the cell centres (cell (i, j, k) at i + mx * (j + my * k), m_a = n_a − 1 cells
// along axis a of n_a nodes, spacing h_a). δ_a is a difference along a over one spacing,
// divided by h_a; μ_a the mean of the two values it differences.
//  - Div, nodes → cells: (Div u)_c = Σ_a δ_a (Π_{b≠a} μ_b) u_a over the 2^D corners of cell c.
//    This is exactly the divergence of the bi/trilinear interpolant at the cell centre,
//    second order, and it uses the corners only: no ghost velocity, so the normal velocity on
//    the boundary enters it as given.
//  - Grad, cells → nodes: (Grad φ)_a = δ_a (Π_{b≠a} μ_b) φ over the 2^D cells around a node,
//    the cells outside the grid being the mirror images of the first cell row about the
//    boundary node plane (ghost cell −1 = cell 0, ghost cell m_a = cell m_a − 1): the discrete
//    ∂φ/∂n = 0. The normal component of Grad φ is exactly zero on the boundary nodes.
//  - L = Div∘Grad acts on cells as Σ_a δ_a² Π_{b≠a} μ_b² on the even (half-sample) extension
//    of φ, which is what FFTW's REDFT10 represents: cos(π k_a (i_a + ½) / m_a) is an exact
//    eigenvector, with eigenvalue
//        λ_k = −Σ_a (4 / h_a²) sin²(θ_a / 2) Π_{b≠a} cos²(θ_b / 2),   θ_a = π k_a / m_a < π.
//    The cosines never vanish (θ < π), so λ_k = 0 only for k = 0: the constant is the only
//    null mode. The checkerboard that a node-centred central-difference Laplacian (REDFT00,
//    θ = π included) has as a second null mode does not arise.
//  So φ = L⁻¹ (Div u with its constant mode removed) gives Div(u − Grad φ) = Div u − L φ =
//  the constant mode of Div u, to round-off; the next paragraph removes that one.
//
// The constant mode and the boundary. The mean of Div u over the cells is the net discrete
// outflow ∮ u·n (trapezoidal rule over the boundary nodes) divided by the volume. No Neumann
// potential changes it (Grad φ has no normal component on the boundary), as in the continuum,
// where ∂φ/∂n = 0 is solvable only for a field with no net outflow. Before the solve, the mean
// outward normal velocity (net outflow / boundary area) is therefore subtracted from the
// normal component on every boundary node, which zeroes the net outflow exactly. So, on the
// boundary: the normal velocity is the input's minus that one uniform offset (zero offset for
// walls, u·n = 0, or any field with no net discrete outflow); the tangential components change
// like the interior ones. The offset and the outflow are reported. After both steps, Div of
// the result is zero to round-off for any input, random noise included.
//
// What it does not do. Div sees only the cell means of the edge differences: the bilinear
// "hourglass" modes (u_x = (−1)^(i+j) on a 2D grid, for instance) have Div = 0 and are kept. The
// interpolant of the projected field has zero divergence at every cell centre, but inside the
// cells its divergence still varies linearly (2D) or bilinearly (3D) about the centre: the
// interpolant the particles move in is not exactly divergence-free (docs/method.md §3), and with
// cubic interpolation not even at the centres. The projection removes the irrotational part of
// the error only; it is O(h²) on smooth solenoidal data (tests/core/test_projection.cpp
// measures all of this).
//
// Thread safety: the functions may be called concurrently; FFTW's planner, which is not
// thread-safe, is entered under a mutex private to the library (FFTW_ESTIMATE plans, created
// per call). Code elsewhere in the process that plans with FFTW concurrently is not covered.
#include <vector>

#include "partrans/core/grid/grid.hpp"
#include "partrans/core/field/grid_field.hpp"

namespace partrans {

/// What one projection did. Divergences are of the discrete Div above, over the cells;
/// "before" is the input, "after" the result. D only ties a report to its field.
template <int D>
struct ProjectionReport {
  double divergence_rms_before = 0;
  double divergence_rms_after = 0;
  double divergence_max_before = 0;  ///< max |Div u| over the cells
  double divergence_max_after = 0;
  double potential_rms = 0;   ///< RMS over the cells of φ (zero mean), velocity × length
  double correction_rms = 0;  ///< RMS over the nodes of |u_after − u_before|
  double net_outflow = 0;     ///< ∮ u·n of the input, trapezoidal on the boundary nodes
  double boundary_offset = 0;  ///< net_outflow / boundary area, taken off the outward normal velocity
};

/// The discrete divergence Div u at the cell centres, (n_a − 1) per axis, x fastest: the
/// operator the projection zeroes, equal to the divergence of the linear interpolant at the
/// cell centres. `values` holds node_count() * D values. Throws ConfigError for a
/// non-uniform grid or an axis with fewer than 3 nodes, InputError for a wrong size or
/// non-finite values.
template <int D>
std::vector<double> discrete_divergence(const Grid<D>& grid, const std::vector<double>& values);

/// Projects one snapshot in place (`values[node * D + c]`) onto Div u = 0, walls on every
/// axis. Errors as discrete_divergence. Cost: two D-dimensional cosine transforms of the
/// cell array and a few passes over the nodes.
template <int D>
ProjectionReport<D> project_divergence_free(const Grid<D>& grid, std::vector<double>& values);

/// Projects every snapshot of `field`; the result keeps its grid, times, interpolation order
/// and origin. One report per snapshot goes to `reports` when not null. Throws ConfigError
/// also when an axis of `field` is periodic (the solver assumes walls).
template <int D>
GridVelocityField<D> project(const GridVelocityField<D>& field,
                             std::vector<ProjectionReport<D>>* reports = nullptr);

extern template std::vector<double> discrete_divergence<2>(const Grid<2>&, const std::vector<double>&);
extern template std::vector<double> discrete_divergence<3>(const Grid<3>&, const std::vector<double>&);
extern template ProjectionReport<2> project_divergence_free<2>(const Grid<2>&, std::vector<double>&);
extern template ProjectionReport<3> project_divergence_free<3>(const Grid<3>&, std::vector<double>&);
extern template GridVelocityField<2> project<2>(const GridVelocityField<2>&,
                                                std::vector<ProjectionReport<2>>*);
extern template GridVelocityField<3> project<3>(const GridVelocityField<3>&,
                                                std::vector<ProjectionReport<3>>*);

}  // namespace partrans
