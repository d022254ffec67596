# atlasd configuration (YAML). Every key is optional; the values below are the defaults.
# Command-line flags (--listen, --db, ...) override this file. An unknown key or a value of
# the wrong type stops atlasd at start-up with a message naming the key.

# HOST:PORT to listen on. Port 0 picks a free port (printed at start-up).
listen: "127.0.0.1:50051"
# The SQLite atlas (WAL mode). Its folder is created if missing.
db: "./var/atlas.db"
# Alignment worker threads; 0 = the number of cores.
workers: 0
# Jobs queued or running at once; an upload beyond that gets RESOURCE_EXHAUSTED.
queue_capacity: 256
# Largest accepted octree upload, bytes (512 MiB).
max_upload_bytes: 536870912
# Decoded-octree cache for region queries, bytes (1 GiB); 0 disables the cache.
cache_bytes: 1073741824
# A region query is estimated before any work from the stored bounding boxes of the submaps it
# would merge (cut by the box, at the region resolution); beyond these caps it is refused with
# RESOURCE_EXHAUSTED. A resolution finer than the finest stored one is always refused.
region_max_voxels: 40000000
# Estimated size of the encoded region reply, bytes (256 MiB).
region_max_reply_bytes: 268435456
# Upload streams open at once; one more gets RESOURCE_EXHAUSTED.
max_concurrent_uploads: 64
# WatchJobs streams open at once (a watcher holds no server thread); one more gets
# RESOURCE_EXHAUSTED.
max_watchers: 256
# trace, debug, info, warn, error, critical, off
log_level: "info"
# On SIGINT/SIGTERM: seconds running jobs get to finish before they are re-queued.
shutdown_grace_seconds: 10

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
