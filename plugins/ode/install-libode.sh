#!/bin/sh
# Install ODE for sim=ode (Debian's libode-dev: ODE 0.16, double precision) if it is missing.
# `make run` and `make test` call it. It installs only as root on Debian or Ubuntu (apt-get,
# after apt-get update if the first try fails); anywhere else it does nothing and says
# nothing: sim=ode itself then says in one line what to install. It never fails the build:
# without ODE the ODE tests skip and the other backends run.
set -u
if /sbin/ldconfig -p 2>/dev/null | grep -q 'libode\.so'; then
    exit 0  # present
fi
[ "$(id -u)" = 0 ] || exit 0
[ -r /etc/debian_version ] && command -v apt-get >/dev/null 2>&1 || exit 0
echo "install-libode.sh: installing libode-dev (ODE 0.16) for sim=ode (apt-get)" >&2
export DEBIAN_FRONTEND=noninteractive
if ! apt-get install -y -qq libode-dev >/dev/null 2>&1; then
    apt-get update -qq >/dev/null 2>&1
    apt-get install -y -qq libode-dev >/dev/null 2>&1 \
        || echo "install-libode.sh: apt-get could not install libode-dev; sim=ode will say what to install" >&2
fi
exit 0
