<?xml version="1.0"?>
<dataset><frame number="0"><objectlist>
<object id="1"><box h="120" w="40" xc="300" yc="300"/></object>
<object id="2"><box h="80.5" w="30" xc="100" yc="200"/></object>
</objectlist></frame>
<frame number="1"><objectlist/></frame></dataset>
