# @package _global_
# tracker=none, the default: no tracker, and nothing added to the config (the global package
# and no keys), so a run's config and fingerprint are those of a run before trackers existed.
# The trackers themselves are plugins' options: plugins/trackers/conf/tracker/.
