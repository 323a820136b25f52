#!/bin/sh
# Makes a private CA and a TLS certificate for bpmcal-coordinator (docs/service.md "TLS").
#   scripts/make-tls-certs.sh DIR NAME [NAME...]
# NAME: every DNS name or IP address clients put in --server (e.g. coord.example.org
# 10.0.0.5). Writes DIR/ca.pem (give to clients and workers: --tls-ca), DIR/ca.key (keep it
# offline), DIR/server.pem and DIR/server.key (the coordinator's --tls-cert / --tls-key).
set -eu
if [ $# -lt 2 ]; then
  echo "usage: $0 DIR NAME [NAME...]" >&2
  exit 2
fi
dir=$1
shift
mkdir -p "$dir"
cd "$dir"
san=""
for name in "$@"; do
  case $name in
    *[!0-9.]*) entry="DNS:$name" ;;  # anything but digits and dots: a DNS name (or IPv6)
    *) entry="IP:$name" ;;
  esac
  case $name in *:*) entry="IP:$name" ;; esac
  san="${san:+$san,}$entry"
done
umask 077
# 1. The CA: a self-signed P-256 key and certificate, valid 10 years.
openssl req -x509 -newkey ec -pkeyopt ec_paramgen_curve:P-256 -nodes -days 3650 \
  -subj "/CN=bpmcal CA" -keyout ca.key -out ca.pem 2>/dev/null
# 2. The coordinator's key and a request for the first name.
openssl req -newkey ec -pkeyopt ec_paramgen_curve:P-256 -nodes \
  -subj "/CN=$1" -keyout server.key -out server.csr 2>/dev/null
# 3. The CA signs it for every name (clients check the subjectAltName), TLS server use only.
printf 'subjectAltName=%s\nextendedKeyUsage=serverAuth\nkeyUsage=critical,digitalSignature\nbasicConstraints=critical,CA:FALSE\n' \
  "$san" > server.ext
openssl x509 -req -in server.csr -CA ca.pem -CAkey ca.key -CAcreateserial -days 825 \
  -extfile server.ext -out server.pem 2>/dev/null
rm -f server.csr server.ext ca.srl
chmod 644 ca.pem server.pem
openssl verify -CAfile ca.pem server.pem >/dev/null
echo "wrote $dir/{ca.pem,ca.key,server.pem,server.key} for $san"
