#!/usr/bin/env bash
# Makes a throw-away certificate authority and, signed by it, a server certificate for
# 127.0.0.1 / localhost and a client certificate, for the TLS tests. Everything is written to
# DIR: ca.crt, server.crt, server.key, client.crt, client.key (and an unrelated other_ca.crt).
# Usage: make_test_certs.sh DIR
set -euo pipefail
dir="$1"
cd "$dir"

make_ca() {  # NAME
  openssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes -days 2 \
    -subj "/CN=octoatlas test $1" -keyout "$1.key" -out "$1.crt" 2>/dev/null
}

sign() {  # NAME CN EXTENSIONS
  openssl req -new -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -nodes \
    -subj "/CN=$2" -keyout "$1.key" -out "$1.csr" 2>/dev/null
  printf '%s\n' "$3" > "$1.ext"
  openssl x509 -req -in "$1.csr" -CA ca.crt -CAkey ca.key -CAcreateserial -days 2 \
    -extfile "$1.ext" -out "$1.crt" 2>/dev/null
}

make_ca ca
make_ca other_ca
sign server localhost "subjectAltName=IP:127.0.0.1,DNS:localhost
extendedKeyUsage=serverAuth"
sign client robot-1 "extendedKeyUsage=clientAuth"
