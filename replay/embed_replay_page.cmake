# cmake -DPAGE=replay_page.html -DTEMPLATE=replay_page.cpp.in -DOUT=replay_page.cpp -P this:
# the replay page's HTML as a C++ string (a build step, so an edited page rebuilds).
file(READ ${PAGE} JUGGLER_REPLAY_PAGE)
configure_file(${TEMPLATE} ${OUT} @ONLY)
