# atlasd configuration (YAML). Every key is optional; the values below are the defaults.
# Every key has a command-line flag (--listen, --db, --align-method, ...; `atlasd --help` lists
# them) that overrides this file. An unknown key or a value of
# the wrong type stops atlasd at start-up with a message naming the key.

# HOST:PORT to listen on. Port 0 picks a free port (printed at start-up).
listen: "127.0.0.1:50051"
# The SQLite atlas (WAL mode). Its folder is created if missing. Or a PostgreSQL database that
# several atlasd may share, "postgresql://USER@HOST:PORT/DBNAME" (the database must exist; the
# password comes from PGPASSWORD or ~/.pgpass, TLS settings from PGSSLMODE and the other PG*
# variables: a URL with a password in it is refused).
db: "./var/atlas.db"
# Alignment worker threads; 0 = as many as the cores hold (cores / align.threads_per_alignment).
# An explicit count whose threads (workers x align.threads_per_alignment) exceed `cores` is
# refused at start-up.
workers: 0
# Cores atlasd may use; 0 = all of the machine's.
cores: 0
# Jobs queued or running at once; an upload beyond that gets RESOURCE_EXHAUSTED.
queue_capacity: 256
# Largest accepted octree upload, bytes (512 MiB).
max_upload_bytes: 536870912
# Octree bytes the atlas may store, every version of every submap counted; an upload that would
# pass it gets RESOURCE_EXHAUSTED and stores nothing. 0 = no cap.
max_total_bytes: 0
# Decoded-octree cache for region queries, bytes (1 GiB); 0 disables the cache.
cache_bytes: 1073741824
# A region query is estimated before any work from the stored bounding boxes of the submaps it
# would merge (cut by the box, at the region resolution); beyond these caps it is refused with
# RESOURCE_EXHAUSTED. A resolution finer than the finest stored one is always refused.
region_max_voxels: 40000000
# Estimated size of the encoded region reply, bytes (256 MiB).
region_max_reply_bytes: 268435456
# Cells of one 2D occupancy grid query (QueryGrid2D, atlasctl grid / render).
region_max_grid_cells: 25000000
# Upload streams open at once; one more gets RESOURCE_EXHAUSTED.
max_concurrent_uploads: 64
# WatchJobs streams open at once (a watcher holds no server thread); one more gets
# RESOURCE_EXHAUSTED.
max_watchers: 256
# trace, debug, info, warn, error, critical, off
log_level: "info"
# On SIGINT/SIGTERM: seconds running jobs get to finish; then their alignments are cancelled and
# the jobs re-queued for the next start.
shutdown_grace_seconds: 10

# Several atlasd nodes on one PostgreSQL atlas: a job is leased to the node running it for
# job_lease_seconds and renewed every job_lease_renew_seconds; the jobs of a node that dies are
# taken by the others once their leases run out. Unused with an SQLite file.
job_lease_seconds: 30
job_lease_renew_seconds: 5
# A job that has waited queued this long on a busy node is taken by a node with an idle worker,
# so all nodes work off one queue; 0: each node runs only the jobs of its own uploads.
job_share_after_seconds: 2

# How the worker pool aligns every upload.
align:
  # One of: default, yaw-search, thesis-sacia-icp, thesis-gcc-icp, ... (atlasctl align --help).
  method: "default"
  # JSON file of aligner parameters (nested objects become dotted keys, as atlasctl align
  # --params reads them); "" = the defaults. method, pair_time_budget_seconds and
  # threads_per_alignment below override the same keys in the file.
  params_file: ""
  # Wall clock of one job (all its pairs together), seconds.
  time_budget_seconds: 300
  # Wall clock of one pair's alignment or refinement, seconds.
  pair_time_budget_seconds: 30
  # Stored submaps one upload of unknown pose is aligned against (other components first).
  max_candidates: 8
  # Threads of one alignment.
  threads_per_alignment: 1
  # Prepared-map cache (clouds, normals, grids per submap version), bytes (512 MiB); 0 = none.
  prepared_cache_bytes: 536870912

# Pose-graph optimisation after each change of the graph, and which edges it leaves out.
graph:
  # An edge disagreeing with the optimised poses by more degrees is suspect ...
  suspect_rotation_deg: 2.0
  # ... or by more metres at the to-submap's box centre, or more voxels of its coarser map.
  suspect_translation_m: 0.25
  suspect_translation_voxels: 4.0
  # Edges left out as suspect per component and optimisation, at most.
  max_suspects: 32
  # Solver iterations of one optimisation.
  max_iterations: 100

# Who may call what. off is allowed only on a loopback listen address (127.0.0.1, ::1,
# localhost) and is the default there; on any other address atlasd refuses to start unless
# auth is on and tls is set.
auth: off
# Accepted bearer tokens: only their SHA-256 is kept here. `atlasctl token new --robot ID`
# (or --role admin) prints a fresh token and its line for this list. A robot token may upload,
# re-version and delete its robot's submaps and read everything; an admin token may do all.
tokens: []
#  - {name: "robot-1", role: robot, robot_id: "robot-1", sha256: <64 hex digits>}
#  - {name: "admin", role: admin, sha256: <64 hex digits>}
# TLS of the listen port, PEM files. With client_ca_file, clients must also show a
# certificate signed by that CA (mutual TLS).
tls: {}
#  cert_file: /etc/octoatlas/server.crt
#  key_file: /etc/octoatlas/server.key
#  client_ca_file: /etc/octoatlas/client-ca.crt
