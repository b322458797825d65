-- error: unknown name 'targts' (did you mean 'targets'?)
-- line: 3
targts{ {position = {2.5, 0, -1.5}} }
