# Ray actors, one simulator each (pip install 'morphdev[ray]').
name: ray
workers: 0   # actors; 0: all cores (local Ray) or the cluster's CPUs (address set)
address: ""   # "": start a local Ray; auto or ray://host:port: join a cluster
timeout: 600.0   # seconds an actor may take for its slice before it is recreated
start_timeout: 180.0   # seconds Ray and the actors may take to start
retries: 1   # recreations of a dead actor (same slice) before the run fails
