#!/bin/sh
# Fails, listing the offending lines, when a library includes a header of a library it must not depend
# on: common/ nothing of dem/, homogenize/, cosserat/; cosserat/ nothing of dem/ or homogenize/;
# homogenize/ of dem/ only the snapshot types (dem/snapshot.h).
root=${1:?usage: include_arrows.sh SOURCE_DIR}
cd "$root" || exit 2
bad=$( {
  grep -rnE '#include "(dem|homogenize|cosserat)/' common
  grep -rnE '#include "(dem|homogenize)/' cosserat
  grep -rnE '#include "(dem|cosserat)/' homogenize | grep -v '#include "dem/snapshot.h"'
} )
if [ -n "$bad" ]; then
  echo "include across the layering:"
  echo "$bad"
  exit 1
fi
echo "include arrows hold"
