#pragma once
// What a snapshot or a checkpoint holds, gathered in global id order so that the file layout
// does not depend on how the particles are spread over ranks or ordered in memory.
#include <cstdint>
#include <string>
#include <vector>

namespace wetcd::io {

struct StateRecord {
  // root attributes
  std::uint64_t step = 0;
  double time = 0;
  double dt = 0;
  int ranks = 1;
  std::string scene_hash;  // fingerprint of the physics keys of the resolved scene
  std::string scene_name;
  // The time step began at (time_origin, step_origin); 0, 0 when read from an older file.
  double time_origin = 0;
  std::uint64_t step_origin = 0;
  // Scenes with a protocol: the phase the run is in at this step (the protocol's length once
  // its last phase ended) and where that phase began; -1 without a protocol.
  std::int64_t protocol_phase = -1;
  std::uint64_t phase_start_step = 0;
  double phase_start_time = 0;
  // Steps since the last series row whose contact solve was capped (SimulationState::capped_steps),
  // so that a restart between rows continues the series' capped_steps; 0 from an older file.
  std::uint64_t capped_steps = 0;
  // The same for the steps that moved a grain further than time.max_step_displacement
  // (SimulationState::displacement_exceeded); 0 from an older file.
  std::uint64_t displacement_exceeded = 0;
  // Full neighbour searches since the last series row (SimulationState::neighbour_rebuilds), the
  // same way; 0 from an older file.
  std::uint64_t neighbour_rebuilds = 0;

  // /particles, N rows, ascending id
  std::vector<std::uint64_t> id;
  std::vector<double> position;          // N*3, row-major
  std::vector<double> velocity;          // N*3
  std::vector<double> angular_velocity;  // N*3
  std::vector<double> radius;            // N
  std::vector<double> film_volume;       // N, or empty for dry scenes (then not written)
  // N: the wall a grain is glued to (rough walls), -1 for a free grain. The glued set is fixed
  // at the start of a run; a restart must not recompute it, since a stress-controlled wall
  // moves while the free grains near it do not travel with it. Empty when read from a file
  // written before it was stored (then not written either).
  std::vector<std::int32_t> glued_wall;

  // /contacts, M rows, ids[0] < ids[1], sorted by (ids[0], ids[1])
  std::vector<std::uint64_t> contact_ids;  // M*2
  std::vector<double> contact_impulse;     // M*3, what ids[0] gives ids[1] over the step

  // /bridges, B rows (liquid scenes: written together with film_volume), sorted by ids
  std::vector<std::uint64_t> bridge_ids;  // B*2, ids[0] < ids[1]
  std::vector<double> bridge_volume;      // B
  std::vector<double> bridge_pressure;    // B, Laplace pressure
  std::vector<double> bridge_force;       // B, capillary attraction at the step's start gap
  // funicular scenes: every bridge site (rank 0's rows), living or ruptured, and its cluster
  std::vector<std::uint32_t> bridge_alive;   // B, 1 living
  std::vector<std::int32_t> bridge_cluster;  // B, -1 free

  // /clusters (funicular scenes; replicated, so rank 0 holds all rows, the others none)
  bool has_clusters = false;
  std::vector<double> cluster_volume, cluster_pressure, cluster_radius, cluster_trapped_gas;  // K
  std::vector<std::uint32_t> cluster_morphology, cluster_pores, cluster_throats, cluster_menisci,
      cluster_bridges;                                   // K
  std::vector<std::int32_t> cluster_of_face;            // F, -1 dry throat
  std::vector<std::int32_t> cluster_of_cell;            // C, -1 not filled
  std::vector<double> cluster_cell_gas;                 // C, trapped gas volume
  std::vector<double> cluster_source_volume;            // 1 value (rank 0)

  // /pores (pressure scenes; the network is replicated, so rank 0 holds all rows, the others none)
  bool has_pores = false;
  std::vector<double> pore_vertex_position;       // V*3 (periodic images and wall mirrors included)
  std::vector<std::uint64_t> pore_vertex_grain;   // V, id of the grain each vertex stands for
  std::vector<std::uint32_t> pore_cell_vertex;    // C*4, indices into the vertices
  std::vector<double> pore_cell_volume;           // C, free pore volume
  std::vector<std::uint32_t> pore_cell_state;     // C, 0 empty, 1 filling, 2 saturated, 3 reservoir
  std::vector<double> pore_cell_saturation;       // C, liquid content / pore volume
  std::vector<double> pore_cell_content;          // C, liquid volume held by the cell
  std::vector<double> pore_cell_pressure;         // C, liquid pressure (0 in empty cells)
  std::vector<double> pore_cell_centre;           // C*3
  std::vector<std::int32_t> pore_face_cells;      // F*2, -1 on the outside
  std::vector<double> pore_face_area, pore_face_r_eff, pore_face_conductance, pore_face_meniscus_radius;  // F
  std::vector<double> pore_reservoir_inflow;      // 1 value (rank 0)
  std::vector<double> pore_cell_cluster_volume;   // C, funicular scenes: liquid of the cell's cluster (0: none)

  // /wall_contacts, K rows
  std::vector<std::uint64_t> wall_contact_particle;  // K (particle id)
  std::vector<std::uint32_t> wall_contact_wall;      // K (index into /walls)
  std::vector<double> wall_contact_impulse;          // K*3, on the grain

  // /walls, W rows
  std::vector<std::string> wall_name;
  std::vector<double> wall_position;  // W*3, the wall's reference point
  std::vector<double> wall_velocity;  // W*3
  std::vector<double> wall_force;     // W*3, exerted by the grains on the wall
  // W*3, where each wall stood when the sample's strains began (Wall::initial_point); written
  // for a closed wall box only (else empty, and not in the file).
  std::vector<double> wall_initial_position;

  // /decomposition/bin_owner: the rank owning each bin when the file was written (rank 0's
  // rows; empty on the others). A restart on the same rank count continues with it.
  std::vector<std::int32_t> bin_owner;

  // How the file was read (io::read_state_file): false, every rank holds all rows; true, this
  // rank holds only its block of the rows of /particles, /contacts, /wall_contacts and /bridges
  // (io::block_rows, in file order), and all rows of the other groups.
  bool spread = false;
  // Bytes of dataset values this rank read: of the tables read in blocks (all rows of them when
  // not spread), and of all datasets.
  std::uint64_t block_bytes_read = 0;
  std::uint64_t bytes_read = 0;

  std::size_t particle_count() const { return id.size(); }
};

}  // namespace wetcd::io
