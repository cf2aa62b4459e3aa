#!/usr/bin/env bash
# Makes a test CA and certificates for drc with openssl: a server certificate (for the names
# given, default localhost and 127.0.0.1) and client certificates for mutual TLS.
# Usage: deploy/make-certs.sh OUT_DIR [SERVER_NAME ...]
# Writes OUT_DIR/{ca.pem,ca.key,server.pem,server.key,arm.pem,arm.key,console.pem,console.key,
# trainer.pem,trainer.key}. For tests and lab setups; use your own PKI in production.
set -euo pipefail
out=${1:?usage: make-certs.sh OUT_DIR [SERVER_NAME ...]}
shift || true
names=("$@")
[[ ${#names[@]} -eq 0 ]] && names=(localhost 127.0.0.1)
mkdir -p "$out"
cd "$out"
days=825

openssl req -x509 -newkey rsa:2048 -nodes -keyout ca.key -out ca.pem -days "$days" \
  -subj "/CN=drc test CA" -addext "basicConstraints=critical,CA:TRUE" \
  -addext "keyUsage=critical,keyCertSign,cRLSign" 2>/dev/null

san=""
for n in "${names[@]}"; do
  if [[ $n =~ ^[0-9.]+$ ]]; then san+="IP:$n,"; else san+="DNS:$n,"; fi
done
san=${san%,}

issue() {  # issue NAME CN EXTENDED_KEY_USAGE [SAN]
  local name=$1 cn=$2 eku=$3 alt=${4:-}
  openssl req -newkey rsa:2048 -nodes -keyout "$name.key" -out "$name.csr" -subj "/CN=$cn" 2>/dev/null
  {
    echo "basicConstraints=CA:FALSE"
    echo "keyUsage=critical,digitalSignature,keyEncipherment"
    echo "extendedKeyUsage=$eku"
    [[ -n $alt ]] && echo "subjectAltName=$alt"
  } > "$name.ext"
  openssl x509 -req -in "$name.csr" -CA ca.pem -CAkey ca.key -CAcreateserial -out "$name.pem" \
    -days "$days" -extfile "$name.ext" 2>/dev/null
  rm -f "$name.csr" "$name.ext"
  chmod 600 "$name.key"
}

# The server's certificate is also its client identity when it calls a trainer under mutual TLS.
issue server "${names[0]}" "serverAuth,clientAuth" "$san"
issue arm "drc-arm" clientAuth
issue console "drc-console" clientAuth
issue trainer "drc-policy" "serverAuth,clientAuth" "$san"
chmod 600 ca.key
echo "make-certs.sh: wrote CA, server (${names[*]}), arm, console and trainer certificates to $out"
