# splay), live¢žo
,Šn ÿs  path: ""
  # Scoÿÿÿÿÿ.fith `--n